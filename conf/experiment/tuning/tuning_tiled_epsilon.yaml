# @package _global_
# Issue 19: exploration at the plateau. The tiled agent's rate is flat from 50,000 steps
# on at 0.955 of greedy-velocity's while it still takes 5% random actions (epsilon
# 0.05). Lower epsilons for both tiled presets, on the 8 tuning seeds 1000-1007 (the
# winner, 0, is now both presets' epsilon).
experiment:
  name: tuning_tiled_epsilon
  compositions:
    - {kind: greedy}
    - {preset: multi_tiled, name: t4_m5, epsilon: 0.05}  # the presets' epsilon until this ran
    - {preset: multi_tiled, name: t4_m5_e02, epsilon: 0.02}
    - {preset: multi_tiled, name: t4_m5_e01, epsilon: 0.01}
    - {preset: multi_tiled, name: t4_m5_e0, epsilon: 0.0}
    - {preset: multi_tiled_realtime, name: t2_m5_e02, epsilon: 0.02}
seeds: 8
first_seed: 1000
steps: 150000
