# @package _global_
# The tuning winner over the paper's long budget, with gamma 0.9 and 0.95 (docs/tuning.md).
defaults:
  - override /agent: plain
experiment:
  name: tuning_150k
  compositions:
    - {name: shared_r025_pmid, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 1.0, 0.5], red_weight: -0.25, shared: true}
    - {name: shared_r025_pmid_g95, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 1.0, 0.5], red_weight: -0.25, shared: true, gamma: 0.95}
seeds: 4
first_seed: 1000
steps: 150000
