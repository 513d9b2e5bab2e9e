# the paper's agent: Shepherds N3 + N7 + N23 (587 Ids), prioritized sum
kind: multi
resolutions: [3, 7, 23]
priorities: null
mode: weighted
alpha: 0.2
gamma: 0.9
epsilon: 0.05
target: max
