# the real PyGame Learning Environment through shepherd.env.waterworld.ple_adapter (needs `ple`)
defaults:
  - waterworld_schema
  - _self_
name: ple
width: 48
height: 48
num_creeps: 8
fps: 30
collision: round
tick_reward: 0.0
win_reward: 5.0
