"""Goal tasks: a controlled point pushed to one goal in a bounded box, E runs in lockstep.

- `vector`: `GoalVectorEnv` (E single Gymnasium goal envs stepped together, their view
  and events), `PointArena` (the box and the actions agents are told of) and `forces`
  (a discrete action as a force).
- `mazes`: the maps, their geometry and the standard episode lengths.
- `pointmass`: `PointMassMaze`, a pure-numpy stand-in with PointMaze's interface.
- `pointmaze`: Gymnasium-Robotics' MuJoCo PointMaze (the `maze` extra), and the batched
  env of a `GoalTask`; `task`: `GoalTask`, what a goal task is, in typed fields.
"""

from shepherd.env.goal.task import GoalTask
from shepherd.env.goal.vector import GOAL_ENVS, GOAL_RADIUS, GoalVectorEnv, PointArena, forces

__all__ = ["GOAL_ENVS", "GOAL_RADIUS", "GoalTask", "GoalVectorEnv", "PointArena", "forces"]
