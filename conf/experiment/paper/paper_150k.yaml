# @package _global_
# The reward targets of the paper's long budget: Multi(3, 7, 23) with the tuned defaults
# against the paper's best figure (4,000 points in 150,000 steps), greedy-velocity,
# random and the monolithic tabular Q-learner,
# 10 seeds x 150,000 steps, 8 creeps.
experiment:
  name: paper_150k
  compositions:
    - {preset: multi_3_7_23}
    - {kind: greedy}
    - {kind: random}
    # gamma 0.8, as its reported runs were made: a composition of another kind took
    # agent=shepherd's values then (monolithic.yaml has 0.9)
    - {kind: monolithic, resolutions: [7], gamma: 0.8}
seeds: 10
steps: 150000
