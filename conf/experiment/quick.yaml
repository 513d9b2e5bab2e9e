# @package _global_
# The default: a small sweep that finishes in about a minute on two cores.
experiment:
  name: quick
  compositions:
    - {kind: shepherd, resolutions: [7]}
    - {preset: multi_3_7_23}
    - {kind: random}
    - {kind: greedy}
seeds: 4
steps: 50000
