# @package _global_
# Uneven velocity bins for single Shepherds (the tuned defaults otherwise), seeds
# 1000-1003, 50,000 steps (docs/tuning.md).
defaults:
  - override /agent: tuned/shepherd_150k
experiment:
  name: tuning_edges_single
  compositions:
    - {name: N7, resolutions: [7]}
    - {name: N7_e5, resolutions: [7], velocity_bins: 5, velocity_edges: [-36, -12, 12, 36]}
    - {name: N23, resolutions: [23]}
    - {name: N23_e5, resolutions: [23], velocity_bins: 5, velocity_edges: [-36, -12, 12, 36]}
    - {name: N3, resolutions: [3]}
    - {name: N3_e5, resolutions: [3], velocity_bins: 5, velocity_edges: [-36, -12, 12, 36]}
seeds: 4
first_seed: 1000
steps: 50000
