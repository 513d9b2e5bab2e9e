# @package _global_
# Issue 28, second pass: around the brake with decisions that end on a cell change (the
# first pass's winner, brake_cell): the longest decision, optimism, exploration, the
# horizon and the lexicographic tolerance. UMaze episodic, 30,000 steps, tuning seeds
# 1000-1015.
defaults:
  - override /env: pointmaze
env:
  brake: true
experiment:
  name: maze_tuning_brake2
  reach: {success: 0.5, window: 5000}
  compositions:
    - {preset: maze_multi, name: brake_cell, hold: 20, hold_until: cell, hold_unit: 10}
    - {preset: maze_multi, name: cell10, hold: 10, hold_until: cell, hold_unit: 10}
    - {preset: maze_multi, name: cell30, hold: 30, hold_until: cell, hold_unit: 10}
    - {preset: maze_multi, name: cell_q0, hold: 20, hold_until: cell, hold_unit: 10, q_init: 0.0}
    - {preset: maze_multi, name: cell_e0, hold: 20, hold_until: cell, hold_unit: 10, epsilon: 0.0}
    - {preset: maze_multi, name: cell_g95, hold: 20, hold_until: cell, hold_unit: 10, gamma: 0.95}
    - {preset: maze_multi, name: cell_tol05, hold: 20, hold_until: cell, hold_unit: 10, tolerance: 0.05}
    - {preset: maze_multi, name: cell_5_10_20, hold: 20, hold_until: cell, hold_unit: 10, resolutions: [5, 10, 20], priorities: [0.25, 0.5, 1.0]}
seeds: 16
first_seed: 1000
steps: 30000
