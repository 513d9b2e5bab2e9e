# stable-baselines3 DQN with Hindsight Experience Replay on a goal task: the 5 discrete
# pushes the tabular agents use (-y, -x, +x, +y, none), MultiInputPolicy on the dict
# observation (pip install '.[deep]'). The sac_her preset's goal-task settings where DQN has
# them (gamma 0.95, learning_rate 1e-3, buffer 1e6, batch 256, learning_starts 1000, soft
# target updates with tau 0.05 every step, a train step per env step), nets of [256, 256];
# exploration anneals to epsilon over the first 10% of the run, as shepherd's DQN does.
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
  train_freq: 1
  gradient_steps: 1
  target_update_interval: 1
  tau: 0.05
  exploration_fraction: 0.1
