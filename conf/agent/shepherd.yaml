# one Shepherd; pick its resolution with agent.resolutions=[23]
kind: shepherd
resolutions: [7]
alpha: 0.2
gamma: 0.9
epsilon: 0.05
target: max
q_init: 0.0
green_weight: 1.0
red_weight: -1.0
