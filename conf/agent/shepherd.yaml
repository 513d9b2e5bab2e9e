# One Shepherd with the tuned defaults (docs/tuning.md, seeds 1000 and up); pick its
# resolution with agent.resolutions=[23]. agent=plain is the paper's plain reading.
kind: shepherd
resolutions: [7]
alpha: 0.2
gamma: 0.8         # with shared Ids the shorter horizon did as well or better (docs/tuning.md)
epsilon: 0.05
target: max
q_init: 0.0
green_weight: 1.0
red_weight: -0.25   # -1 keeps the agent so far from red creeps that it misses greens
velocity_bins: 3    # the player's velocity in the state: the game has inertia
shared: true        # Ids tied by goal offset: every transition teaches every position
