# @package _global_
# The deep baselines on maze_umaze's task (PointMaze UMaze, episodic): SAC+HER with RL
# Zoo's goal-task settings and DQN+HER on the Shepherds' five pushes, 5 seeds x 30,000
# steps (SAC+HER trains at about 30 ms a step on one core: 15 minutes a run).
defaults:
  - override /env: pointmaze
experiment:
  name: maze_umaze_deep
  reach: {success: 0.5, window: 5000}  # as maze_umaze's
  compositions:
    - {preset: sac_her, name: sac_her}
    - {preset: dqn_maze, name: dqn_her}
seeds: 5
steps: 30000
