# @package _global_
# The real-time setting on PointMaze UMaze, episodic (docs/maze.md, "Real time on one
# core"): every learner does only the learning one core sustains at the robot's 100 Hz.
# The deep learners train every few steps instead of every step (sac_her_realtime.yaml,
# dqn_maze_realtime.yaml: the interval and the measurement it came from); the Shepherds
# keep every update, which costs them about 2% of the 10 ms period (bench/maze_speed.py).
# At 100 Hz, 30,000 steps are five minutes of the robot's life. The same seeds and task
# as maze_umaze_deep, whose deep runs train every step: the report of both folders shows
# what the real-time budget costs each deep learner.
defaults:
  - override /env: pointmaze
experiment:
  name: maze_umaze_realtime
  reach: {success: 0.5, window: 5000}  # as maze_umaze's
  compositions:
    - {preset: maze_multi_fine, name: fine_5_10}
    - {preset: maze_multi, name: multi_5_10}
    - {preset: sac_her_realtime, name: sac_her_realtime}
    - {preset: dqn_maze_realtime, name: dqn_her_realtime}
seeds: 10
steps: 30000
