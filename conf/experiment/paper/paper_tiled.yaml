# @package _global_
# Issue 19's test: the tiled Multi-Shepherds (conf/agent/multi_tiled.yaml, and
# multi_tiled_realtime.yaml within the real-time budget) against
# greedy-velocity and the tuned Multi-Shepherd they grew from, on the reported seeds 0-99
# over 150,000 steps (docs/reproduction.md: the ratio to greedy at 50,000 and 150,000).
experiment:
  name: paper_tiled
  compositions:
    - {preset: multi_tiled}
    - {preset: multi_tiled_realtime}  # two tilings: within 100 us p99
    - {preset: multi_3_7_23}
    - {kind: greedy}
seeds: 100
steps: 150000
