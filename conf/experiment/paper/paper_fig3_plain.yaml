# @package _global_
# The paper's Fig. 3 with the plain reading (agent=plain): single Shepherds N5-N90, one seed each, 150,000 steps, 8 creeps.
defaults:
  - override /agent: plain
experiment:
  name: paper_fig3_plain
  compositions:
    - {kind: shepherd, resolutions: [5]}
    - {kind: shepherd, resolutions: [10]}
    - {kind: shepherd, resolutions: [20]}
    - {kind: shepherd, resolutions: [30]}
    - {kind: shepherd, resolutions: [40]}
    - {kind: shepherd, resolutions: [50]}
    - {kind: shepherd, resolutions: [60]}
    - {kind: shepherd, resolutions: [70]}
    - {kind: shepherd, resolutions: [80]}
    - {kind: shepherd, resolutions: [90]}
seeds: 1
steps: 150000
