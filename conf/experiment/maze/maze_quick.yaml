# @package _global_
# A quick look at every agent on MuJoCo's PointMaze UMaze, the episodic protocol (needs
# the maze extra, and the deep extra for SAC+HER and DQN): about half a minute on two
# cores. shepherd-run experiment=maze/maze_quick; full size: docs/maze.md.
defaults:
  - override /env: pointmaze
experiment:
  name: maze_quick
  compositions:
    - {preset: maze_shepherd, name: N10}
    - {preset: maze_multi, name: multi_5_10}
    - {kind: random}
    - {kind: scripted}
    - {preset: sac_her, name: sac_her}
    - {preset: dqn_maze, name: dqn_her}
seeds: 2
steps: 1500
