# @package _global_
# Fig. 4 for the tiled agent (conf/agent/multi_tiled.yaml): its components alone, each the
# tuned Shepherd of conf/agent/shepherd.yaml on four offset tilings with the max over the
# 1- to 5-step targets, acting greedily as the tiled agent does (epsilon 0), and the tiled
# Multi-Shepherd, 100 seeds, 50,000 steps, 8 creeps
# (paper_fig4: the same for the tuned agents without tilings or n-step targets).
experiment:
  name: paper_fig4_tiled
  compositions:
    - {kind: shepherd, resolutions: [3], tilings: 4, n_step: 5, n_step_max: true, epsilon: 0.0}
    - {kind: shepherd, resolutions: [7], tilings: 4, n_step: 5, n_step_max: true, epsilon: 0.0}
    - {kind: shepherd, resolutions: [23], tilings: 4, n_step: 5, n_step_max: true, epsilon: 0.0}
    - {preset: multi_tiled}
seeds: 100
steps: 50000
