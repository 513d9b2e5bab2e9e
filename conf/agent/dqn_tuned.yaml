# sb3's DQN as tune_dqn's search left it (docs/reproduction.md: the best of its 8 trials,
# trial 3, on tuning seeds 1000-1001 x 30,000 steps; values as Optuna drew them)
kind: dqn
gamma: 0.9
epsilon: 0.19054980230339702  # exploration_final_eps
learning_rate: 0.0016053955926854306
net_arch: [64, 64]
sb3_kwargs:
  batch_size: 512
  buffer_size: 50000
  exploration_fraction: 0.47804181736161194
  target_update_interval: 1
  learning_starts: 1000
  train_freq: 1
  gradient_steps: -1
