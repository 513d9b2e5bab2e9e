# The paper's agent: Shepherds N3 + N7 + N23 (587 Ids), prioritized sum, with the tuned
# defaults (docs/tuning.md): with shared Ids the fine N23 leads, N3 pulls from afar.
kind: multi
resolutions: [3, 7, 23]
priorities: [0.25, 0.5, 1.0]
mode: weighted
alpha: 0.2
gamma: 0.8         # with shared Ids the shorter horizon did as well or better (docs/tuning.md)
epsilon: 0.05
target: max
green_weight: 1.0
red_weight: -0.25
velocity_bins: 5
velocity_edges: [-36, -12, 12, 36]  # uneven: fine near rest, coarse at speed (docs/tuning.md)
shared: true
