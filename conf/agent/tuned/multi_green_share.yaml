# Frozen tuning stage: the Multi-Shepherd(3, 7, 23) as tuning_green_share left it
# (docs/tuning.md): tuned/multi_reds with N23's red weight -1 scaled by the board's share
# of greens. tuning_alpha ran on it (alpha 0.3 won: conf/agent/multi_3_7_23.yaml). Never
# edit it: retune conf/agent/multi_3_7_23.yaml.
kind: multi
resolutions: [3, 7, 23]
priorities: [0.25, 0.5, 1.0]
mode: lexicographic
tolerance: 0.01
alpha: 0.2
gamma: 0.8
epsilon: 0.05
target: max
q_init: 0.0
green_weight: 1.0
red_weight: -0.25
red_weights: [0, 0, -1]
red_scale: green_share
velocity_bins: 5
velocity_edges: [-36, -12, 12, 36]
shared: true
