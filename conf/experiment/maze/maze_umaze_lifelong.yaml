# @package _global_
# PointMaze UMaze, the lifelong protocol: one life, the goal re-drawn when reached
# (docs/maze.md). Shepherds at the map's resolution and twice it, their Multi-Shepherd,
# and the references, 20 seeds x 100,000 steps. The deep baselines on the same task: maze_umaze_deep.
defaults:
  - override /env: pointmaze_lifelong
experiment:
  name: maze_umaze_lifelong
  reach: {goals: 5, window: 5000}  # the report's steps to 5 goals per 1,000 steps
  compositions:
    - {preset: maze_shepherd, name: N5, resolutions: [5]}
    - {preset: maze_shepherd, name: N10}
    - {preset: maze_multi, name: multi_5_10}
    - {preset: maze_multi_fine, name: fine_5_10}
    - {kind: random}
    - {kind: scripted}
seeds: 20
steps: 100000
