# @package _global_
# PointMaze UMaze, the episodic protocol (docs/maze.md): Shepherds at
# the map's resolution and twice it, their Multi-Shepherd, and the references, 20 seeds
# x 100,000 steps. The deep baselines on the same task: maze_umaze_deep.
defaults:
  - override /env: pointmaze
experiment:
  name: maze_umaze
  reach: {success: 0.5, window: 5000}  # the report's steps to 50% success
  compositions:
    - {preset: maze_shepherd, name: N5, resolutions: [5]}
    - {preset: maze_shepherd, name: N10}
    - {preset: maze_multi, name: multi_5_10}
    - {preset: maze_multi_fine, name: fine_5_10}
    - {kind: random}
    - {kind: scripted}
seeds: 20
steps: 100000
