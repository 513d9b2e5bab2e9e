# @package _global_
# Uneven velocity bins (agent.velocity_edges) for the tuned Multi-Shepherd(3, 7, 23), on
# the tuning seeds 1000-1003, at 50,000 and 150,000 steps (docs/tuning.md): the tuned
# agent's three uniform bins over +-36 px/s cannot tell 1 px/step from 15.
defaults:
  - override /agent: tuned/multi_150k
experiment:
  name: tuning_velocity
  compositions:
    - {name: tuned}
    - {name: edges5, velocity_bins: 5, velocity_edges: [-36, -12, 12, 36]}
    - {name: edges7, velocity_bins: 7, velocity_edges: [-100, -36, -12, 12, 36, 100]}
seeds: 4
first_seed: 1000
steps: 150000
