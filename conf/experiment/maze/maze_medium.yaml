# @package _global_
# PointMaze Medium (8 x 8 cells), the episodic protocol (docs/maze.md):
# Shepherds at the map's resolution and twice it, their Multi-Shepherd and the
# references, 10 seeds x 150,000 steps.
defaults:
  - override /env: pointmaze
env:
  maze: Medium
experiment:
  name: maze_medium
  reach: {success: 0.5, window: 10000}  # steps to 50% success (16 episodes a window)
  compositions:
    - {preset: maze_shepherd, name: N8, resolutions: [8]}
    - {preset: maze_shepherd, name: N16, resolutions: [16]}
    - {preset: maze_multi, name: multi_8_16, resolutions: [8, 16]}
    - {preset: maze_multi_fine, name: fine_8_16, resolutions: [8, 16]}
    - {kind: random}
    - {kind: scripted}
seeds: 10
steps: 150000
