# Frozen tuning stage: the single Shepherd as tuning_150k left it (docs/tuning.md), the
# state tuning_edges_single ran on. Never edit it: retune conf/agent/shepherd.yaml.
kind: shepherd
resolutions: [7]
alpha: 0.2
gamma: 0.8
epsilon: 0.05
target: max
q_init: 0.0
green_weight: 1.0
red_weight: -0.25
velocity_bins: 3
shared: true
