# @package _global_
# Settling on the point (docs/maze.md, "Tuning"): the episodic protocol scores the last
# step, and maze_multi touches the goal in most episodes but ends on it in fewer. Levers
# for the end of an episode, on UMaze, 50,000 steps, tuning seeds 1000-1003.
defaults:
  - override /env: pointmaze
experiment:
  name: maze_tuning_episodic
  compositions:
    - {preset: maze_multi, name: multi_5_10}
    # a finer Shepherd whose goal cell lies inside the 0.45 m success radius
    - {preset: maze_multi, name: multi_5_10_20, resolutions: [5, 10, 20], priorities: [0.25, 0.5, 1.0]}
    # finer velocity bins near rest, where stopping is decided
    - {preset: maze_multi, name: multi_5_10_v5, velocity_bins: 5, velocity_edges: [-1.0, -0.3, 0.3, 1.0]}
    # shorter decisions
    - {preset: maze_multi, name: multi_5_10_hold5, hold: 5, gamma: 0.99}
seeds: 4
first_seed: 1000
steps: 50000
