# @package _global_
# Issue 28: the brake action (env.brake, shepherd/env/goal/vector.py) with maze_multi and with
# the levers that might pay once the ball can stop: replay, velocity bins fine near rest,
# offset tilings, decisions that end on a cell change (agents/decisions.py). UMaze episodic, 30,000 steps, tuning seeds 1000-1015.
defaults:
  - override /env: pointmaze
env:
  brake: true
experiment:
  name: maze_tuning_brake
  reach: {success: 0.5, window: 5000}
  compositions:
    - {preset: maze_multi, name: brake}
    - {preset: maze_multi, name: brake_r16, replay: 16}
    - {preset: maze_multi, name: brake_v5, velocity_bins: 5, velocity_edges: [-1.5, -0.4, 0.4, 1.5]}
    - {preset: maze_multi, name: brake_t4, tilings: 4}
    - {preset: maze_multi, name: brake_cell, hold: 20, hold_until: cell, hold_unit: 10}
    - {preset: maze_multi, name: brake_cell_t4, hold: 20, hold_until: cell, hold_unit: 10, tilings: 4}
seeds: 16
first_seed: 1000
steps: 30000
