# stable-baselines3 PPO (sb3's defaults: 2048-step rollouts, 10 epochs of 64-sample
# minibatches) on the normalised observation (pip install '.[deep]').
kind: ppo
gamma: 0.99
learning_rate: 0.0003
net_arch: [64, 64]
sb3_kwargs: {}
