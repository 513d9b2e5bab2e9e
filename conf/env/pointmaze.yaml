# Gymnasium-Robotics' PointMaze (MuJoCo; pip install -e '.[maze]'), the episodic protocol:
# episodes of the map's standard length, success scored on an episode's last step
# (docs/maze.md). Also: env=pointmaze_lifelong, env=pointmass (no MuJoCo).
defaults:
  - goal_schema
  - _self_
name: pointmaze
maze: UMaze  # UMaze, Open, Medium or Large; or give maze_map, a list of rows
maze_map: null
reward_type: sparse  # or dense
continuing_task: true
reset_target: false
protocol: episodic
episode_steps: null  # null: the map's standard length (UMaze 300, Medium 600, ...)
force: 1.0
