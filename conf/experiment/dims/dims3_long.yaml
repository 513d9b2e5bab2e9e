# @package _global_
# The three-axis WaterWorld of dims3 over the paper's Fig. 3 budget (150,000 steps):
# does the Shepherds' lead over random grow with time in 3D as it does in 2D?
# The paper's plain reading of the agents (agent=plain), the results in docs/dimensions.md.
defaults:
  - override /agent: plain
env:
  dims: 3
  depth: 48
experiment:
  name: dims3_long
  compositions:
    - {kind: shepherd, resolutions: [5]}
    - {kind: shepherd, resolutions: [7]}
    - {kind: random}
seeds: 2
steps: 150000
