# A Multi-Shepherd for PointMaze (docs/maze.md; chosen by experiment=maze/maze_tuning on the
# tuning seeds): a coarse Shepherd with one cell per maze cell (N5 on UMaze's 5 x 5 map)
# and a fine one at twice that, the fine one deciding, the coarse one breaking its ties
# (mostly far from the goal, where the fine Ids have learned nothing yet). Per-Id tables:
# the walls make every cell's world different, so shared Ids do not fit.
kind: multi
resolutions: [5, 10]  # the map's size and twice it; maze_medium uses [8, 16]
priorities: [0.5, 1.0]
mode: lexicographic
tolerance: 0.01
alpha: 0.3
gamma: 0.98         # per decision of `hold` steps
epsilon: 0.05
target: max
q_init: 0.5         # optimistic: an untried action looks worth a try to every Id
green_weight: 1.0   # the goal's Id
red_weight: 0.0     # a goal task has no bad goals
red_weights: null
red_scale: fixed
velocity_bins: 3    # over +-5 m/s, the ball's limit
velocity_edges: null
shared: false
hold: 10            # decide every 10 steps (0.1 s): PointMaze steps 0.01 s
