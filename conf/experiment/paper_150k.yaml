# @package _global_
# The reward targets of the paper's long budget: Multi(3, 7, 23) with the tuned defaults
# against the paper's best figure (4,000 points in 150,000 steps), greedy-velocity,
# random and the monolithic tabular Q-learner,
# 10 seeds x 150,000 steps, 8 creeps.
experiment:
  name: paper_150k
  compositions:
    - {kind: multi, resolutions: [3, 7, 23], priorities: [0.25, 0.5, 1.0],
       velocity_bins: 5, velocity_edges: [-36, -12, 12, 36],
       red_weights: [0, 0, -1], red_scale: green_share,
       mode: lexicographic, tolerance: 0.01, alpha: 0.3}
    - {kind: greedy}
    - {kind: random}
    - {kind: monolithic, resolutions: [7]}
seeds: 10
steps: 150000
