# @package _global_
# Reference baselines on Fig. 4's budget: random, greedy-velocity and the monolithic
# tabular Q-learner, 100 seeds x 50,000 steps, 8 creeps.
experiment:
  name: paper_baselines
  compositions:
    - {kind: random}
    - {kind: greedy}
    - {kind: monolithic, resolutions: [7]}
seeds: 100
steps: 50000
