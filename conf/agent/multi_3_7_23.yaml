# The paper's agent: Shepherds N3 + N7 + N23 (587 Ids), prioritized sum, with the tuned
# defaults (docs/tuning.md): N7 leads, N23 refines, N3 pulls from afar.
kind: multi
resolutions: [3, 7, 23]
priorities: [0.25, 1.0, 0.5]
mode: weighted
alpha: 0.2
gamma: 0.9
epsilon: 0.05
target: max
green_weight: 1.0
red_weight: -0.25
velocity_bins: 3
shared: true
