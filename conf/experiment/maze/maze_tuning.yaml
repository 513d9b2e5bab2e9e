# @package _global_
# How maze_multi and maze_shepherd were chosen (docs/maze.md, "Tuning"): the levers on
# PointMaze UMaze in the lifelong protocol, 50,000 steps, on the tuning seeds 1000-1003
# (the reported experiments use seeds from 0). Each row changes one thing.
defaults:
  - override /env: pointmaze_lifelong
experiment:
  name: maze_tuning
  compositions:
    # the paper's plain reading on the maze: N10, a decision every step, no prior
    - {preset: maze_shepherd, name: N10_plain, hold: 1, gamma: 0.95}
    - {preset: maze_shepherd, name: N10_hold10_q0}
    - {preset: maze_shepherd, name: N10_hold10, q_init: 0.5}
    - {preset: maze_shepherd, name: N10_hold5, hold: 5, gamma: 0.99, q_init: 0.5}
    - {preset: maze_shepherd, name: N10_shared, shared: true, q_init: 0.5}
    - {preset: maze_shepherd, name: N5, resolutions: [5], q_init: 0.5}
    - {preset: maze_shepherd, name: N15, resolutions: [15], q_init: 0.5}
    - {preset: maze_multi, name: multi_5_10_q0, q_init: 0.0}
    - {preset: maze_multi, name: multi_5_10}
    - {preset: maze_multi, name: multi_5_10_weighted, mode: weighted}
    - {preset: maze_multi, name: multi_5_15, resolutions: [5, 15]}
    - {preset: maze_multi, name: multi_3_5_10, resolutions: [3, 5, 10], priorities: [0.25, 0.5, 1.0]}
    - {kind: random, name: random}
    - {kind: random, name: random_hold10, hold: 10}
    - {kind: scripted}
seeds: 4
first_seed: 1000
steps: 50000
