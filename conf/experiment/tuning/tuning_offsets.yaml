# @package _global_
# Issue 19: how the tilings are offset. The tiled agent (conf/agent/multi_tiled.yaml) puts
# its four tilings on the diagonal (tiling t moved t / 4 of a cell on both axes); Sutton &
# Barto's displacements (1, 3) spread them over the cell instead (`tiling_offsets:
# uneven`), with 4 and with 8 tilings, against the preset and greedy-velocity on the 8
# tuning seeds 1000-1007.
experiment:
  name: tuning_offsets
  compositions:
    - {preset: multi_3_7_23}
    - {kind: greedy}
    # at epsilon 0.05, as the presets were when this ran (they act greedily since
    # tuning_tiled_epsilon)
    - {preset: multi_tiled, name: t4_m5, epsilon: 0.05}
    - {preset: multi_tiled, name: t4u_m5, tiling_offsets: uneven, epsilon: 0.05}
    - {preset: multi_tiled, name: t8u_m5, tilings: 8, tiling_offsets: uneven, epsilon: 0.05}
seeds: 8
first_seed: 1000
steps: 150000
