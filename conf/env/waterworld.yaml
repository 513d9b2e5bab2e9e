# shepherd's PLE-exact WaterWorld, 8 creeps as in the paper
defaults:
  - waterworld_schema
  - _self_
name: waterworld
width: 48
height: 48
num_creeps: 8
fps: 30
collision: round
tick_reward: 0.0
win_reward: 5.0
dims: 2  # axes: 1, 2 (PLE) or 3 (docs/dimensions.md)
depth: 48  # z size, used only when dims = 3
