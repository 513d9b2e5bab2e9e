# one tabular Q-learner on the game reward: own cell x nearest green x nearest red offsets
kind: monolithic
resolutions: [7]
offset_resolution: 5
alpha: 0.2
gamma: 0.9
epsilon: 0.05
