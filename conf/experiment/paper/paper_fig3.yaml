# @package _global_
# The paper's Fig. 3: single Shepherds N5-N90, 150,000 steps, 8 creeps, with the tuned
# defaults (paper_fig3_plain: the plain reading). The paper ran one seed each; here 100
# (docs/reproduction.md: about 40 minutes of the two cores; seeds=1 is the paper's run).
experiment:
  name: paper_fig3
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
seeds: 100
steps: 150000
