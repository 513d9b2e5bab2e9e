# Frozen tuning stage: the Multi-Shepherd(3, 7, 23) as tuning_reds left it (docs/tuning.md):
# tuned/multi_velocity with only N23 pushed by reds (0 / 0 / -0.25), combined
# lexicographically at tolerance 0.01. tuning_lex and tuning_green_share ran on it.
# Never edit it: retune conf/agent/multi_3_7_23.yaml.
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
red_weights: [0, 0, -0.25]
red_scale: fixed
velocity_bins: 5
velocity_edges: [-36, -12, 12, 36]
shared: true
