# @package _global_
# Issue 7, "any dimension": a one-axis WaterWorld (a 48 px line, 8 creeps, PLE's rules on
# x; docs/dimensions.md). K = N Ids, 3 actions (left, right, noop).
# The paper's plain reading of the agents (agent=plain), the results in docs/dimensions.md.
defaults:
  - override /agent: plain
env:
  dims: 1
experiment:
  name: dims1
  compositions:
    - {kind: shepherd, resolutions: [5]}
    - {kind: shepherd, resolutions: [11]}
    - {kind: shepherd, resolutions: [22]}
    - {preset: plain, kind: multi, resolutions: [5, 11, 22]}
    - {kind: random}
    - {kind: greedy}
seeds: 4
steps: 50000
