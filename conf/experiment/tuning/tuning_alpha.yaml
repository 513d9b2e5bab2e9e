# @package _global_
# The Multi-Shepherd's learning rate and exploration on 8 fresh tuning seeds (1004-1011),
# 150,000 steps: alpha 0.3 learned faster than 0.2 in tuning_green_share, within the noise
# at 150,000 steps; here it won both budgets and became the default (docs/tuning.md).
defaults:
  - override /agent: tuned/multi_green_share
experiment:
  name: tuning_alpha
  compositions:
    - {name: a2}
    - {name: a3, alpha: 0.3}
    - {name: a4, alpha: 0.4}
    - {name: a3_eps02, alpha: 0.3, epsilon: 0.02}
seeds: 8
first_seed: 1004
steps: 150000
