# @package _global_
# The deep baselines on maze_medium's task (PointMaze Medium, episodic, 150,000 steps): its
# env, steps and seeds, with SAC+HER and DQN+HER as on UMaze (maze_umaze_deep). SAC+HER
# costs about 80 agent core-seconds per 1,000 steps here (results/CONTENTS.md): about 3.5
# core-hours a run, so its 10 seeds accumulate in results/ over several sittings.
defaults:
  - /experiment/maze/maze_medium
  - _self_
experiment:
  name: maze_medium_deep
  compositions:
    - {preset: sac_her, name: sac_her}
    - {preset: dqn_maze, name: dqn_her}
