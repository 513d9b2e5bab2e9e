# The plain reading of the paper (docs/reproduction.md): the state is the player's cell only,
# W = +1 per green and -1 per red creep, one table per Id. The paper_*_plain experiments
# and the tuning sweeps (docs/tuning.md) start from it.
kind: shepherd
resolutions: [7]
alpha: 0.2
gamma: 0.9
epsilon: 0.05
target: max
q_init: 0.0
green_weight: 1.0
red_weight: -1.0
velocity_bins: 1
shared: false
