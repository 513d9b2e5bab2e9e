# @package _global_
# Tuning on seeds disjoint from the reported ones (1000 and up): the state with the
# player's velocity, gamma and Multi-Shepherd priorities (docs/tuning.md).
defaults:
  - override /agent: plain
experiment:
  name: tuning
  compositions:
    - {name: N7, kind: shepherd, resolutions: [7]}
    - {name: N7_v3, kind: shepherd, resolutions: [7], velocity_bins: 3}
    - {name: N7_v3_g95, kind: shepherd, resolutions: [7], velocity_bins: 3, gamma: 0.95}
    - {name: N10_v3_g95, kind: shepherd, resolutions: [10], velocity_bins: 3, gamma: 0.95}
    - {name: multi_v3_fine_first, preset: plain, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3,
       priorities: [0.25, 0.5, 1.0]}
seeds: 8
first_seed: 1000
steps: 50000
