# @package _global_
# Issue 7, "any dimension": the same Shepherds on a three-axis WaterWorld (48^3 px box,
# 8 creeps, PLE's rules per axis; docs/dimensions.md). K = N^3 Ids, 7 actions.
# The paper's plain reading of the agents (agent=plain), the results in docs/dimensions.md.
defaults:
  - override /agent: plain
env:
  dims: 3
  depth: 48
experiment:
  name: dims3
  compositions:
    - {kind: shepherd, resolutions: [3]}
    - {kind: shepherd, resolutions: [5]}
    - {kind: shepherd, resolutions: [7]}
    - {preset: plain, kind: multi, resolutions: [3, 5]}
    - {kind: random}
    - {kind: greedy}
seeds: 4
steps: 50000
