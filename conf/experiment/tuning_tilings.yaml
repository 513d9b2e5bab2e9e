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
seeds: 8
first_seed: 1000
steps: 150000
