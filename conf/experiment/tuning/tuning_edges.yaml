# @package _global_
# Around the uneven velocity bins (tuning_velocity's edges5), seeds 1000-1003, 50,000
# steps: other edges, red weight, discount, exploration, learning rate, a fourth Shepherd
# (docs/tuning.md).
defaults:
  - override /agent: tuned/multi_150k
experiment:
  name: tuning_edges
  compositions:
    - {name: e5, velocity_bins: 5, velocity_edges: [-36, -12, 12, 36]}
    - {name: e5_red05, velocity_bins: 5, velocity_edges: [-36, -12, 12, 36], red_weight: -0.5}
    - {name: e5_g85, velocity_bins: 5, velocity_edges: [-36, -12, 12, 36], gamma: 0.85}
    - {name: e5_n46, velocity_bins: 5, velocity_edges: [-36, -12, 12, 36], resolutions: [3, 7, 23, 46], priorities: [0.25, 0.5, 1.0, 1.0]}
    - {name: e5_eps02, velocity_bins: 5, velocity_edges: [-36, -12, 12, 36], epsilon: 0.02}
    - {name: e5_a3, velocity_bins: 5, velocity_edges: [-36, -12, 12, 36], alpha: 0.3}
    - {name: e5b, velocity_bins: 5, velocity_edges: [-60, -20, 20, 60]}
    - {name: e5c, velocity_bins: 5, velocity_edges: [-24, -6, 6, 24]}
seeds: 4
first_seed: 1000
steps: 50000
