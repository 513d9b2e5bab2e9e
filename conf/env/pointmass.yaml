# A pure-numpy point-mass maze with PointMaze's interface (shepherd/env/goal/pointmass.py):
# the same maps, draws and scoring with simpler physics, and no MuJoCo needed.
defaults:
  - goal_schema
  - _self_
name: pointmass
maze: UMaze
maze_map: null
reward_type: sparse
continuing_task: true
reset_target: false
protocol: episodic
episode_steps: null
force: 1.0
