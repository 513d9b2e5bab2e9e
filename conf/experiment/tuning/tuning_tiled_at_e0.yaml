# @package _global_
# Was tuning_tiled_e0.yaml; still named tuning_tiled_e0 (results in outputs/tuning_tiled_e0).
# Issue 19: around the greedy-acting tiled agent (conf/agent/multi_tiled.yaml, epsilon 0):
# its learning rate, lexicographic tolerance and discount once it no longer explores, on
# the 8 tuning seeds 1000-1007 against greedy-velocity.
experiment:
  name: tuning_tiled_e0
  compositions:
    - {kind: greedy}
    - {preset: multi_tiled, name: t4_m5_e0}
    - {preset: multi_tiled, name: e0_a2, alpha: 0.2}
    - {preset: multi_tiled, name: e0_tol005, tolerance: 0.005}
    - {preset: multi_tiled, name: e0_tol02, tolerance: 0.02}
    - {preset: multi_tiled, name: e0_g85, gamma: 0.85}
seeds: 8
first_seed: 1000
steps: 150000
