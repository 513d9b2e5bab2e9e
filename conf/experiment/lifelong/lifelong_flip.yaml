# @package _global_
# Green and red swap meaning at step 75,000 of 150,000 (docs/lifelong.md): a creep shown
# green then costs -1 and a red one pays +1 (the game is PLE's throughout; only the
# colours shown swap). The Shepherd (N7, agent=shepherd) and the Multi-Shepherd
# (multi_3_7_23) with weights never updated, told at the switch (an agent event), and
# learned from the rewards (weights: learned); DQN and PPO learn from the rewards anyway.
# Every composition is the same agent as its plain counterpart before step 75,000.
env:
  events:
    - {step: 75000, swap: true}
experiment:
  name: lifelong_flip
  compositions:
    - {name: multi_given, preset: multi_3_7_23}
    - {name: multi_told, preset: multi_3_7_23, events: [{step: 75000, swap: true}]}
    - {name: multi_learned, preset: multi_3_7_23, weights: learned}
    - {name: N7_given, preset: shepherd}
    - {name: N7_told, preset: shepherd, events: [{step: 75000, swap: true}]}
    - {name: N7_learned, preset: shepherd, weights: learned}
    - {kind: dqn, learning_rate: null, net_arch: null}
    - {kind: ppo, learning_rate: null, net_arch: null}
seeds: 20
steps: 150000
