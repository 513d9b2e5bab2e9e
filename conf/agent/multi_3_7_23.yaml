# The paper's agent: Shepherds N3 + N7 + N23 (587 Ids) with the tuned defaults
# (docs/tuning.md): with shared Ids the fine N23 leads; combined lexicographically, N23
# decides and N7, then N3, break its near-ties; only N23 is pushed by red creeps, the
# less the fewer greens are left.
kind: multi
resolutions: [3, 7, 23]
priorities: [0.25, 0.5, 1.0]
mode: lexicographic  # N23 decides; the others choose among its actions within tolerance
tolerance: 0.01     # field units (docs/tuning.md: 0.01-0.015 best, 0.006 and 0.02 close)
alpha: 0.3          # learns faster than 0.2 and ends level (docs/tuning.md, tuning_alpha)
gamma: 0.8         # with shared Ids the shorter horizon did as well or better (docs/tuning.md)
epsilon: 0.05
target: max
green_weight: 1.0
red_weight: -0.25
red_weights: [0, 0, -1]  # the coarse Shepherds only pull: their wide pushes drove the
                         # player into corners once reds filled the board (docs/tuning.md)
red_scale: green_share   # a red weighs red_weights x greens / creeps: a board of reds
                         # pushes less, so the player goes through to its last greens
velocity_bins: 5
velocity_edges: [-36, -12, 12, 36]  # uneven: fine near rest, coarse at speed (docs/tuning.md)
shared: true
