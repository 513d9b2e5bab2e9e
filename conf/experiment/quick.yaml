# @package _global_
# The default: a small sweep that finishes in about a minute on two cores.
experiment:
  name: quick
  compositions:
    - {kind: shepherd, resolutions: [7]}
    - {kind: multi, resolutions: [3, 7, 23], priorities: [0.25, 0.5, 1.0],
       velocity_bins: 5, velocity_edges: [-36, -12, 12, 36],
       red_weights: [0, 0, -1], red_scale: green_share,
       mode: lexicographic, tolerance: 0.01, alpha: 0.3}
    - {kind: random}
    - {kind: greedy}
seeds: 4
steps: 50000
