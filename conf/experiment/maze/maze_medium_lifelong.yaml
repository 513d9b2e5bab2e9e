# @package _global_
# PointMaze Medium (8 x 8 cells), the lifelong protocol: one life, the goal re-drawn
# when reached (docs/maze.md). Shepherds at the map's resolution and twice it, their
# Multi-Shepherd and the references, 10 seeds x 150,000 steps.
defaults:
  - override /env: pointmaze_lifelong
env:
  maze: Medium
experiment:
  name: maze_medium_lifelong
  reach: {goals: 3, window: 10000}  # steps to 3 goals per 1,000 steps
  compositions:
    - {preset: maze_shepherd, name: N8, resolutions: [8]}
    - {preset: maze_shepherd, name: N16, resolutions: [16]}
    - {preset: maze_multi, name: multi_8_16, resolutions: [8, 16]}
    - {preset: maze_multi_fine, name: fine_8_16, resolutions: [8, 16]}
    - {kind: random}
    - {kind: scripted}
seeds: 10
steps: 150000
