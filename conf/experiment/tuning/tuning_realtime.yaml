# @package _global_
# Issue 19: the tiled agent within the real-time budget. conf/agent/multi_tiled.yaml (4
# tilings, max over 5 horizons) takes about 65 us per act + learn at one run and over
# 100 us at p99; fewer tilings or horizons cost less (bench/agent_speed.py). What each
# cheaper setting keeps of the score, on the 8 tuning seeds 1000-1007.
experiment:
  name: tuning_realtime
  compositions:
    - {preset: multi_3_7_23}
    - {kind: greedy}
    # at epsilon 0.05, as the presets were when this ran (they act greedily since
    # tuning_tiled_epsilon)
    - {preset: multi_tiled, name: t4_m5, epsilon: 0.05}
    - {preset: multi_tiled, name: t2_m5, tilings: 2, epsilon: 0.05}
    - {preset: multi_tiled, name: t3_m3, tilings: 3, n_step: 3, epsilon: 0.05}
    - {preset: multi_tiled, name: t4_m3, tilings: 4, n_step: 3, epsilon: 0.05}
seeds: 8
first_seed: 1000
steps: 150000
