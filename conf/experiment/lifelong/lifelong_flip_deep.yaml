# @package _global_
# lifelong_flip's deep agents alone (DQN and PPO on its swap at step 75,000), the same runs
# (same specs, same hashes) kept in results/ so that their 20 seeds accumulate over
# sittings: about 2.5 agent core-seconds per 1,000 steps, 6-7 minutes a run on one core.
defaults:
  - /experiment/lifelong/lifelong_flip
  - _self_
experiment:
  name: lifelong_flip_deep
  compositions:
    - {kind: dqn, learning_rate: null, net_arch: null}
    - {kind: ppo, learning_rate: null, net_arch: null}
