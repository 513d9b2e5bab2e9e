# @package _global_
# Offset tilings (tile coding, shepherd/agents/tiles.py): the tuned Multi-Shepherd with
# its fine N23 (or every resolution) as T offset tilings acting on their mean field,
# on the 8 tuning seeds 1000-1007, 150,000 steps, against the tuned Multi-Shepherd and
# greedy-velocity on the same seeds.
experiment:
  name: tuning_tilings
  compositions:
    - {preset: multi_3_7_23}
    - {kind: greedy}
    - {preset: multi_3_7_23, name: n23_t2, tilings: [1, 1, 2]}
    - {preset: multi_3_7_23, name: n23_t3, tilings: [1, 1, 3]}
    - {preset: multi_3_7_23, name: n23_t4, tilings: [1, 1, 4]}
    - {preset: multi_3_7_23, name: all_t2, tilings: 2}
    - {preset: multi_3_7_23, name: all_t4, tilings: 4}
    # the coarse Shepherds' tilings cost little (9 and 49 Ids a tiling, N23's 529)
    - {preset: multi_3_7_23, name: all_t3, tilings: 3}
    - {preset: multi_3_7_23, name: c44_1, tilings: [4, 4, 1]}
    - {preset: multi_3_7_23, name: c44_2, tilings: [4, 4, 2]}
    - {preset: multi_3_7_23, name: c44_3, tilings: [4, 4, 3]}
    - {preset: multi_3_7_23, name: c88_1, tilings: [8, 8, 1]}
    - {preset: multi_3_7_23, name: all_t4_a4, tilings: 4, alpha: 0.4}
    - {preset: multi_3_7_23, name: all_t4_tol006, tilings: 4, tolerance: 0.006}
seeds: 8
first_seed: 1000
steps: 150000
