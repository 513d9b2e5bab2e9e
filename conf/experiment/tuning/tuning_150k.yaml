# @package _global_
# The tuning winners over the paper's long budget (docs/tuning.md).
defaults:
  - override /agent: plain
experiment:
  name: tuning_150k
  compositions:
    - {name: shared_r025_pmid, preset: plain, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 1.0, 0.5], red_weight: -0.25, shared: true}
    - {name: shared_r025_pmid_g95, preset: plain, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 1.0, 0.5], red_weight: -0.25, shared: true, gamma: 0.95}
    - {name: shared_r025_fine, preset: plain, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 0.5, 1.0], red_weight: -0.25, shared: true}
    - {name: shared_r025_fine_a1, preset: plain, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 0.5, 1.0], red_weight: -0.25, shared: true, alpha: 0.1}
    - {name: shared_r025_fine_g8, preset: plain, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 0.5, 1.0], red_weight: -0.25, shared: true, gamma: 0.8}
    - {name: shared_r025_pmid_a05, preset: plain, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 1.0, 0.5], red_weight: -0.25, shared: true, alpha: 0.05}
seeds: 4
first_seed: 1000
steps: 150000
