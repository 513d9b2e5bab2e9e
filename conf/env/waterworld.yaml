# shepherd's PLE-exact WaterWorld, 8 creeps as in the paper
name: waterworld
width: 48
height: 48
num_creeps: 8
fps: 30
collision: round
tick_reward: 0.0
win_reward: 5.0
