# @package _global_
# n-step targets for every Id (agent.n_step, shepherd/agents/nstep.py; uncorrected
# off-policy) on the tuned Multi-Shepherd, 8 tuning seeds (1000-1007) x 150,000 steps,
# against n = 1 (the preset as it is) and greedy-velocity on the same seeds.
experiment:
  name: tuning_nstep
  compositions:
    - {preset: multi_3_7_23}
    - {preset: multi_3_7_23, name: n2, n_step: 2}
    - {preset: multi_3_7_23, name: n3, n_step: 3}
    - {preset: multi_3_7_23, name: n5, n_step: 5}
    - {kind: greedy}
seeds: 8
first_seed: 1000
steps: 150000
