# Frozen tuning stage: the Multi-Shepherd(3, 7, 23) as tuning_150k left it (docs/tuning.md):
# shared Ids, red weight -0.25, N23-led priorities, gamma 0.8, three uniform velocity bins,
# the weighted sum. tuning_velocity and tuning_edges ran on it. Never edit it: retune
# conf/agent/multi_3_7_23.yaml.
kind: multi
resolutions: [3, 7, 23]
priorities: [0.25, 0.5, 1.0]
mode: weighted
tolerance: 1.0e-06
alpha: 0.2
gamma: 0.8
epsilon: 0.05
target: max
q_init: 0.0
green_weight: 1.0
red_weight: -0.25
red_weights: null
red_scale: fixed
velocity_bins: 3
velocity_edges: null
shared: true
