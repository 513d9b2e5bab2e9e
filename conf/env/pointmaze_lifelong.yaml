# PointMaze in the lifelong protocol: one life with no time limit, the goal re-drawn
# each time it is reached; scored in goals reached per 1,000 steps (docs/maze.md).
defaults:
  - goal_schema
  - _self_
name: pointmaze
maze: UMaze
maze_map: null
reward_type: sparse
continuing_task: true
reset_target: true
protocol: lifelong
episode_steps: null
force: 1.0
