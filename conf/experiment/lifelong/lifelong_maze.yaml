# @package _global_
# The goal region moves mid-run (docs/lifelong.md): UMaze in the lifelong protocol (one
# life, a new goal drawn on reaching one), goals drawn in the two ends of the top corridor
# until step 20,000, then in the two ends of the bottom one (the same distances by the
# maze's symmetry, so the same rate can be reached). The walls do not change. Shepherds
# (N10, Multi(5, 10)) against SAC+HER, with the scripted path-follower as the reference.
defaults:
  - override /env: pointmaze_lifelong
env:
  maze_map:
    - [1, 1, 1, 1, 1]
    - [1, g, 0, g, 1]
    - [1, 1, 1, 0, 1]
    - [1, 0, 0, 0, 1]
    - [1, 1, 1, 1, 1]
  events:
    - step: 20000
      maze_map:
        - [1, 1, 1, 1, 1]
        - [1, 0, 0, 0, 1]
        - [1, 1, 1, 0, 1]
        - [1, g, 0, g, 1]
        - [1, 1, 1, 1, 1]
experiment:
  name: lifelong_maze
  compositions:
    - {preset: maze_shepherd, name: N10}
    - {preset: maze_multi, name: multi_5_10}
    - {kind: scripted}
    - {preset: sac_her, name: sac_her}
seeds: 10
steps: 40000
