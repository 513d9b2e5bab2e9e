"""The discrete action set both families share: a push each way along each of D axes,
then none (A = 2D + 1), in PyGame Learning Environment's WaterWorld order for D = 2.

WaterWorld's `Rules` and a goal task's `PointArena` both are `AxisActions`; a goal task
turns an action into a force by the same thrust table (`shepherd.env.goal.vector.forces`).
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

#: PLE's action set, in the order `getActionSet()` returns it: [K_w, K_a, K_d, K_s, None].
#: These are the D = 2 game's; `action_names(dims)` gives every D's.
ACTION_NAMES = ("up", "left", "right", "down", "noop")
NUM_ACTIONS = len(ACTION_NAMES)  # D = 2 (PLE); elsewhere use `Rules.num_actions`

#: Unit thrust per action index, (A, 2) as (dx, dy); screen y grows downward.
THRUST = np.array([[0.0, -1.0], [-1.0, 0.0], [1.0, 0.0], [0.0, 1.0], [0.0, 0.0]])

#: The numbers of axes the game supports; the board's size per axis is width (x), height
#: (y) and depth (z).
DIMS = (1, 2, 3)

#: Thrust actions per number of axes, (name, axis, sign), noop excluded. D = 2 is PLE's
#: order; D = 1 is it without the y actions; D = 3 adds -z, +z after it. NOOP is always
#: the last action (index 2D), so "the last action" means noop in every game.
_THRUSTS = {
    1: (("left", 0, -1), ("right", 0, 1)),
    2: (("up", 1, -1), ("left", 0, -1), ("right", 0, 1), ("down", 1, 1)),
    3: (
        ("up", 1, -1),
        ("left", 0, -1),
        ("right", 0, 1),
        ("down", 1, 1),
        ("in", 2, -1),
        ("out", 2, 1),
    ),
}


def action_names(dims: int) -> tuple[str, ...]:
    """The game's A = 2D + 1 action names in index order, noop last."""
    return tuple(name for name, _, _ in _THRUSTS[dims]) + ("noop",)


def thrust(dims: int) -> np.ndarray:
    """(A, D) unit thrust per action index; D = 2 gives `THRUST` exactly."""
    table = np.zeros((2 * dims + 1, dims))
    for a, (_, axis, sign) in enumerate(_THRUSTS[dims]):
        table[a, axis] = sign
    return table


class AxisActions:
    """The action set of a world of `dims` axes (WaterWorld's `Rules`, a goal task's
    `PointArena`): a push each way per axis, then none."""

    dims: int

    @property
    def num_actions(self) -> int:
        """A = 2D + 1: a thrust each way per axis, then noop (5 for PLE's D = 2)."""
        return 2 * self.dims + 1

    @property
    def action_names(self) -> tuple[str, ...]:
        return action_names(self.dims)

    @property
    def thrust(self) -> np.ndarray:
        """(A, D) unit thrust per action index."""
        return thrust(self.dims)


def action_space(num_actions: int = NUM_ACTIONS) -> spaces.Discrete:
    """PLE's five actions: 0 up, 1 left, 2 right, 3 down, 4 noop; or a D-axis game's 2D + 1
    (`action_names`)."""
    return spaces.Discrete(num_actions)


def check_actions(actions: np.ndarray, dims: int = 2) -> np.ndarray:
    """Return `actions` as an int array, or raise ValueError if any is outside 0..2D
    (0..4 for PLE's D = 2)."""
    arr = np.asarray(actions)
    last = 2 * dims  # noop, the last action
    if arr.dtype.kind not in "iu":
        if arr.dtype.kind == "f" and np.all(np.isfinite(arr)) and np.all(arr == np.round(arr)):
            arr = arr.astype(np.int64)
        else:
            raise ValueError(f"action must be an integer in 0..{last}, got {actions!r}")
    if arr.size and (arr.min() < 0 or arr.max() > last):
        raise ValueError(f"action must be in 0..{last} {action_names(dims)}, got {actions!r}")
    return arr
