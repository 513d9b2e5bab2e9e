# @package _global_
# Just the `agent` group's agent: shepherd-run experiment=single agent=monolithic seeds=2
experiment:
  name: single
  compositions: []
seeds: 4
steps: 20000
