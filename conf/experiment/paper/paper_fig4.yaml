# @package _global_
# The paper's Fig. 4: N3, N7, N23 and Multi(3, 7, 23), 100 seeds, 50,000 steps, 8 creeps,
# with the tuned defaults of conf/agent/shepherd.yaml and multi_3_7_23.yaml (paper_fig4_plain:
# the plain reading).
experiment:
  name: paper_fig4
  compositions:
    - {kind: shepherd, resolutions: [3]}
    - {kind: shepherd, resolutions: [7]}
    - {kind: shepherd, resolutions: [23]}
    - {preset: multi_3_7_23}
seeds: 100
steps: 50000
