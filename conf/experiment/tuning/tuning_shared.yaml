# @package _global_
# Around the winner of tuning_multi (shared Ids, red weight -0.25, N7-led priorities):
# exploration, learning rate, discount, velocity bins, priorities (docs/tuning.md).
defaults:
  - override /agent: plain
experiment:
  name: tuning_shared
  compositions:
    - {name: s_eps01, preset: plain, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 1.0, 0.5], red_weight: -0.25, shared: true, epsilon: 0.01}
    - {name: s_a1, preset: plain, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 1.0, 0.5], red_weight: -0.25, shared: true, alpha: 0.1}
    - {name: s_a05, preset: plain, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 1.0, 0.5], red_weight: -0.25, shared: true, alpha: 0.05}
    - {name: s_g8, preset: plain, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 1.0, 0.5], red_weight: -0.25, shared: true, gamma: 0.8}
    - {name: s_v5, preset: plain, kind: multi, resolutions: [3, 7, 23], velocity_bins: 5, priorities: [0.25, 1.0, 0.5], red_weight: -0.25, shared: true}
    - {name: s_fine, preset: plain, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 0.5, 1.0], red_weight: -0.25, shared: true}
    - {name: s_r015, preset: plain, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 1.0, 0.5], red_weight: -0.15, shared: true}
    - {name: s_r035, preset: plain, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 1.0, 0.5], red_weight: -0.35, shared: true}
seeds: 4
first_seed: 1000
steps: 50000
