# @package _global_
# Issue 19: the two leads that paid, together. Offset tilings (tuning_tilings: T = 3-4 on
# every resolution, +586 to +607 over 150,000 steps) and the max over n-step horizons
# (tuning_nstep: m5, +673), each alone and combined, on the 8 tuning seeds 1000-1007,
# against the tuned Multi-Shepherd and greedy-velocity on the same seeds.
experiment:
  name: tuning_tiles_nstep
  compositions:
    - {preset: multi_3_7_23}
    - {kind: greedy}
    - {preset: multi_3_7_23, name: all_t4, tilings: 4}
    - {preset: multi_3_7_23, name: m5, n_step: 5, n_step_max: true}
    - {preset: multi_3_7_23, name: t3_m5, tilings: 3, n_step: 5, n_step_max: true}
    - {preset: multi_3_7_23, name: t4_m5, tilings: 4, n_step: 5, n_step_max: true}
    - {preset: multi_3_7_23, name: t4_m8, tilings: 4, n_step: 8, n_step_max: true}
seeds: 8
first_seed: 1000
steps: 150000
