# @package _global_
# Issue 28, second pass on the brake (env.brake): the settings around maze_multi that the
# brake may move (shorter holds, optimism, horizon, the lexicographic tolerance).
# UMaze episodic, 30,000 steps, tuning seeds 1000-1015.
defaults:
  - override /env: pointmaze
env:
  brake: true
experiment:
  name: maze_tuning_brake2
  reach: {success: 0.5, window: 5000}
  compositions:
    - {preset: maze_multi, name: brake}
    - {preset: maze_multi, name: brake_hold5, hold: 5, gamma: 0.99}
    - {preset: maze_multi, name: brake_q0, q_init: 0.0}
    - {preset: maze_multi, name: brake_g95, gamma: 0.95}
    - {preset: maze_multi, name: brake_tol05, tolerance: 0.05}
    - {preset: maze_multi, name: brake_cell10, hold: 10, hold_until: cell, hold_unit: 10}
seeds: 16
first_seed: 1000
steps: 30000
