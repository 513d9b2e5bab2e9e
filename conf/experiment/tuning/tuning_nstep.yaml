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
    # second round: n = 2 and 3 with alpha, gamma and the lexicographic tolerance moved
    # (longer targets smooth the fields: more of N23's actions fall within the tolerance)
    - {preset: multi_3_7_23, name: n2_g75, n_step: 2, gamma: 0.75}
    - {preset: multi_3_7_23, name: n2_g85, n_step: 2, gamma: 0.85}
    - {preset: multi_3_7_23, name: n2_a2, n_step: 2, alpha: 0.2}
    - {preset: multi_3_7_23, name: n2_tol005, n_step: 2, tolerance: 0.005}
    - {preset: multi_3_7_23, name: n3_tol005, n_step: 3, tolerance: 0.005}
    - {preset: multi_3_7_23, name: n3_g75, n_step: 3, gamma: 0.75}
    - {preset: multi_3_7_23, name: tol005, tolerance: 0.005}  # n = 1, the control
    # third round: the max over horizons 1..n (agent.n_step_max), and n = 2 with a wider
    # tolerance (0.005 lost)
    - {preset: multi_3_7_23, name: m2, n_step: 2, n_step_max: true}
    - {preset: multi_3_7_23, name: m3, n_step: 3, n_step_max: true}
    - {preset: multi_3_7_23, name: m5, n_step: 5, n_step_max: true}
    - {preset: multi_3_7_23, name: n2_tol015, n_step: 2, tolerance: 0.015}
    - {preset: multi_3_7_23, name: tol015, tolerance: 0.015}  # n = 1, the control
    # fourth round: around the max over 5 horizons, which won the third
    - {preset: multi_3_7_23, name: m8, n_step: 8, n_step_max: true}
    - {preset: multi_3_7_23, name: m5_g85, n_step: 5, n_step_max: true, gamma: 0.85}
    - {preset: multi_3_7_23, name: m5_a4, n_step: 5, n_step_max: true, alpha: 0.4}
seeds: 8
first_seed: 1000
steps: 150000
