# @package _global_
# The paper's Fig. 4 with the plain reading (agent=plain): N3, N7, N23 and
# Multi(3, 7, 23), 100 seeds, 50,000 steps, 8 creeps.
defaults:
  - override /agent: plain
experiment:
  name: paper_fig4_plain
  compositions:
    - {kind: shepherd, resolutions: [3]}
    - {kind: shepherd, resolutions: [7]}
    - {kind: shepherd, resolutions: [23]}
    - {preset: plain, kind: multi, resolutions: [3, 7, 23]}
seeds: 100
steps: 50000
