"""The games agents play, in two families that share only what agents see of them.

- `shepherd.env.waterworld`: WaterWorld, exactly as PyGame Learning Environment plays it,
  single and batched, for D = 1, 2 or 3 axes, and the adapter to the real PLE.
- `shepherd.env.goal`: goal tasks, a point pushed to one goal in a box or maze
  (Gymnasium-Robotics' PointMaze, the pure-numpy point-mass, a user's own env).
- shared here: `view` (the `WorldView` and `StepEvents` agents read) and `actions` (the
  discrete action set, a push each way per axis, then none). Neither family imports the
  other (tests/test_layers.py).

The names below are WaterWorld's, kept at the package level where users import them.
"""

from shepherd.env.actions import ACTION_NAMES, NUM_ACTIONS
from shepherd.env.waterworld.board import Boards, StepResult
from shepherd.env.waterworld.envs import WaterWorld, WaterWorldVectorEnv
from shepherd.env.waterworld.rules import Rules
from shepherd.env.waterworld.single import Board
from shepherd.env.waterworld.single_nd import first_deal_is_dead

__all__ = [
    "ACTION_NAMES",
    "NUM_ACTIONS",
    "Board",
    "Boards",
    "Rules",
    "StepResult",
    "WaterWorld",
    "WaterWorldVectorEnv",
    "first_deal_is_dead",
]
