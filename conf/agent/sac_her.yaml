# stable-baselines3 SAC with Hindsight Experience Replay on a goal task's dict observation
# (MultiInputPolicy; goal tasks only, shepherd/agents/deep_goal.py; pip install '.[deep]').
# The usual HER settings for goal-conditioned tasks: RL Zoo's SAC+HER entries
# (rl-baselines3-zoo hyperparams/her.yml, parking-v0: net_arch [256, 256, 256], gamma 0.95,
# learning_rate 1e-3, buffer 1e6, batch 256, n_sampled_goal 4, strategy future; FetchReach:
# learning_starts 1000) and its published goal-task configs (huggingface.co/sb3, e.g.
# tqc-PandaStack-v1: tau 0.05). HER's n_sampled_goal and strategy: sb3_kwargs.replay_buffer_kwargs.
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
