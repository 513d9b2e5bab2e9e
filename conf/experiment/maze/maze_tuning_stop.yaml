# @package _global_
# Issue 28, first pass: the WaterWorld levers (issue 19's tilings, the max over n-step
# targets, greedy acting) and finer velocity bins near rest, each on maze_multi, UMaze
# episodic, 30,000 steps, tuning seeds 1000-1015 (docs/maze.md, "Stopping on the goal").
defaults:
  - override /env: pointmaze
experiment:
  name: maze_tuning_stop
  reach: {success: 0.5, window: 5000}
  compositions:
    - {preset: maze_multi, name: multi_5_10}
    - {preset: maze_multi, name: e0, epsilon: 0.0}
    - {preset: maze_multi, name: t2, tilings: 2}
    - {preset: maze_multi, name: t4, tilings: 4}
    - {preset: maze_multi, name: m5, n_step: 5, n_step_max: true}
    - {preset: maze_multi, name: v5, velocity_bins: 5, velocity_edges: [-1.5, -0.4, 0.4, 1.5]}
    # decisions that end when the fine Shepherd's cell changes, at most 20 steps, gamma per
    # 10 steps (the prototype's best lever)
    - {preset: maze_multi, name: cell, hold: 20, hold_until: cell, hold_unit: 10}
seeds: 16
first_seed: 1000
steps: 30000
