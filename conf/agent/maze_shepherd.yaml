# One Shepherd for PointMaze with maze_multi's settings but q_init (docs/maze.md); pick its
# resolution with agent.resolutions=[10].
kind: shepherd
resolutions: [10]
alpha: 0.3
gamma: 0.98
epsilon: 0.05
target: max
q_init: 0.0         # tuning: optimism helped the Multi-Shepherd, not one Shepherd
green_weight: 1.0
red_weight: 0.0
velocity_bins: 3
shared: false
hold: 10
