# stable-baselines3 DQN on the normalised observation (pip install '.[deep]'); every
# training step is a step of the run. Further sb3 arguments: agent.sb3_kwargs={...}
kind: dqn
gamma: 0.99
epsilon: 0.05  # final exploration rate, reached after 10% of the run
learning_rate: 0.001
net_arch: [64, 64]
sb3_kwargs: {}
