# sac_her.yaml within PointMaze's real-time budget on one core: the robot steps at 100 Hz
# (a MuJoCo step is 10 ms of simulated time), so a step's env, act and updates must fit in
# 10 ms. Measured with `python bench/deep_realtime.py --presets sac_her` on the 2-core AMD
# EPYC machine, quiet, one torch thread, 2,000 steps after learning_starts (2026-12-24):
# env 0.29 ms, act 1.78 ms, one gradient update 65.9 ms, so one core sustains 0.11
# updates a step at 90% of the period: a gradient update every 10 steps instead of every
# step. Everything else is sac_her's (restated here: a preset is one file).
kind: sac
her: true
gamma: 0.95
learning_rate: 0.001
net_arch: [256, 256, 256]
sb3_kwargs:
  buffer_size: 1000000
  batch_size: 256
  learning_starts: 1000  # at least one episode (UMaze 300 steps): HER samples finished ones
  tau: 0.05
  train_freq: 10  # the real-time budget (above); sac_her: 1
  gradient_steps: 1
