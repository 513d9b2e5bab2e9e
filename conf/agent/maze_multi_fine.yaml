# maze_multi that stops on the goal (issue 28, docs/maze.md "Stopping on the goal"; chosen
# on the tuning seeds 1000-1015 by maze_tuning_stop and maze_tuning_brake): the brake
# action (push against the velocity), and decisions that end when the fine Shepherd's
# cell changes (at most 20 steps), learned with gamma per 10 steps, the preset's horizon.
# maze_multi stays as it was, so its runs keep their hashes.
kind: multi
resolutions: [5, 10]  # the map's size and twice it; maze_medium uses [8, 16]
priorities: [0.5, 1.0]
mode: lexicographic
tolerance: 0.01
alpha: 0.3
gamma: 0.98         # per 10 steps (hold_unit), whatever a decision's length
epsilon: 0.05
target: max
q_init: 0.5
green_weight: 1.0
red_weight: 0.0
red_weights: null
red_scale: fixed
velocity_bins: 3
velocity_edges: null
shared: false
hold: 20            # a decision's longest: it ends sooner when the fine cell changes
hold_until: cell
hold_unit: 10
brake: true         # the sixth action: full force against the velocity on each axis
