# sb3's PPO as tune_ppo's search left it (docs/reproduction.md: the best of its 8 trials,
# trial 0, on tuning seeds 1000-1001 x 30,000 steps; values as Optuna drew them)
kind: ppo
gamma: 0.9
learning_rate: 0.00044303752452182633
net_arch: [256, 256]
sb3_kwargs:
  n_steps: 1024
  batch_size: 128
  n_epochs: 5
  ent_coef: 0.0029087355177892554
  clip_range: 0.4
  gae_lambda: 0.95
  max_grad_norm: 0.7
  vf_coef: 0.6667667154456677
