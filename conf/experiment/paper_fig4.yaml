# @package _global_
# The paper's Fig. 4: N3, N7, N23 and Multi(3, 7, 23), 100 seeds, 50,000 steps, 8 creeps,
# with the tuned defaults of conf/agent/shepherd.yaml (paper_fig4_plain: the plain reading).
experiment:
  name: paper_fig4
  compositions:
    - {kind: shepherd, resolutions: [3]}
    - {kind: shepherd, resolutions: [7]}
    - {kind: shepherd, resolutions: [23]}
    - {kind: multi, resolutions: [3, 7, 23], priorities: [0.25, 0.5, 1.0],
       velocity_bins: 5, velocity_edges: [-36, -12, 12, 36],
       red_weights: [0, 0, -1], red_scale: green_share,
       mode: lexicographic, tolerance: 0.01, alpha: 0.3}
seeds: 100
steps: 50000
