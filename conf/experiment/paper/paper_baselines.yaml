# @package _global_
# Reference baselines on Fig. 4's budget: random, greedy-velocity and the monolithic
# tabular Q-learner, 100 seeds x 50,000 steps, 8 creeps.
experiment:
  name: paper_baselines
  compositions:
    - {kind: random}
    - {kind: greedy}
    # gamma 0.8, as its reported runs were made: a composition of another kind took
    # agent=shepherd's values then (monolithic.yaml has 0.9)
    - {kind: monolithic, resolutions: [7], gamma: 0.8}
seeds: 100
steps: 50000
