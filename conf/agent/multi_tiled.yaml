# The tuned Multi-Shepherd(3, 7, 23) of multi_3_7_23.yaml on four offset tilings per
# resolution, learning from the max over the 1- to 5-step targets (docs/tuning.md, issue
# 19: `tuning_tiles_nstep`'s t4_m5, the best learned agent against greedy-velocity), acting
# greedily (epsilon 0: `tuning_tiled_epsilon`).
# Everything else is multi_3_7_23's; that preset and the paper's plain reading stay as
# they are.
kind: multi
resolutions: [3, 7, 23]
priorities: [0.25, 0.5, 1.0]
mode: lexicographic
tolerance: 0.01
alpha: 0.3
gamma: 0.8
epsilon: 0.0  # no random actions: every Id learns off-policy from every step anyway,
              # and 5% random moves cost 0.02 of greedy's total (tuning_tiled_epsilon)
target: max
green_weight: 1.0
red_weight: -0.25
red_weights: [0, 0, -1]
red_scale: green_share
velocity_bins: 5
velocity_edges: [-36, -12, 12, 36]
shared: true
tilings: 4    # T = 4 copies of each grid, shifted by t / 4 cell: the field varies at 4N
n_step: 5     # every Id's target is the best of its 1- to 5-step returns:
n_step_max: true  # a goal two steps away is credited at once, a detour is not
