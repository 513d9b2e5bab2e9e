# dqn_maze.yaml within PointMaze's real-time budget on one core (100 Hz: 10 ms a step for
# the env, the act and the updates). Measured with `python bench/deep_realtime.py
# --presets dqn_maze` on the 2-core AMD EPYC machine, quiet, one torch thread, 2,000 steps
# after learning_starts (2026-12-24): env 0.41 ms, act 1.43 ms, one gradient update
# 14.4 ms, so one core sustains 0.50 updates a step at 90% of the period: an update every
# 3 steps instead of every step. The soft target update (tau 0.05) follows each gradient
# step, as in dqn_maze. Everything else is dqn_maze's (restated: a preset is one file).
kind: dqn
her: true
gamma: 0.95
epsilon: 0.05
learning_rate: 0.001
net_arch: [256, 256]
sb3_kwargs:
  buffer_size: 1000000
  batch_size: 256
  learning_starts: 1000
  train_freq: 3  # the real-time budget (above); dqn_maze: 1
  gradient_steps: 1
  target_update_interval: 3  # a soft update per gradient step, as dqn_maze
  tau: 0.05
  exploration_fraction: 0.1
