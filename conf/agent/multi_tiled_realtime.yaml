# multi_tiled.yaml within the real-time budget: two offset tilings per resolution instead
# of four, the same max over the 1- to 5-step targets. act + learn at one run: p50 ~50 us,
# p99 71-87 us on the 2-core machine when it is quiet (bench/agent_speed.py; up to 114 us
# in noisy runs), where four tilings take p99 91-166 us. On the reported seeds it scores
# as four tilings do (docs/reproduction.md: paper_tiled).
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
tilings: 2    # T = 2 copies of each grid, the second shifted by half a cell
n_step: 5     # every Id's target is the best of its 1- to 5-step returns:
n_step_max: true  # a goal two steps away is credited at once, a detour is not
