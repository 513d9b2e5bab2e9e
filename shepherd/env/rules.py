"""WaterWorld's constants, as PLE derives them from the board size (FACTS.md sections 1-8),
for D = 1, 2 or 3 axes (D = 2 is PLE's game; docs/dimensions.md)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from shepherd.checks import finite_number, positive_int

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
    3: (("up", 1, -1), ("left", 0, -1), ("right", 0, 1), ("down", 1, 1),
        ("in", 2, -1), ("out", 2, 1)),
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


#: Per-step velocity decay on an axis that did not touch a wall (independent of dt).
FRICTION = 0.975

#: pygame's float -> int conversion for Rect coordinates: "round" (pygame >= 2.3, half away
#: from zero) or "trunc" (pygame <= 2.2 and PLE's own pygame 1.9 era).
COLLISION_RULES = ("round", "trunc")


@dataclass(frozen=True)
class Rules:
    """A validated WaterWorld configuration and the constants PLE derives from it.

    PLE's game has two axes (`dims=2`, the default). With `dims=1` the board is the x axis
    only; with `dims=3` a z axis of `depth` pixels follows y. Every rule applies per axis
    as PLE applies it to x and y (docs/dimensions.md): the player's wall test on z is y's
    strict `>`, creeps spawn in the height's interval on every axis (PLE's quirk of drawing
    x from it too; with one axis there is no height, and the width's interval is used),
    and the radius, thrust and creep speeds follow the width alone, as in PLE.

    Args:
        width, height: board size in pixels (PLE's defaults: 48 x 48).
        num_creeps: creeps on the board at all times (PLE's default 3; the paper uses 8).
        fps: frames per second; dt = (1000 / fps) / 1000 s, exactly as PLE's forced clock.
        collision: Rect rounding rule, one of COLLISION_RULES.
        tick_reward: added to the score every step (PLE's `rewards["tick"]`, default 0).
        win_reward: added on the step that removes the last green creep (PLE's +5).
        dims: D, the number of axes, one of DIMS.
        depth: the z size in pixels (used only when dims == 3).
    """

    width: int = 48
    height: int = 48
    num_creeps: int = 3
    fps: int = 30
    collision: str = "round"
    tick_reward: float = 0.0
    win_reward: float = 5.0
    dims: int = 2
    depth: int = 48
    radius: int = field(init=False)
    speed: float = field(init=False)
    dt: float = field(init=False)

    def __post_init__(self):
        for name in ("width", "height", "num_creeps", "fps", "dims", "depth"):
            object.__setattr__(self, name, positive_int(name, getattr(self, name)))
        if self.dims not in DIMS:
            raise ValueError(f"dims must be one of {DIMS} (axes of the board), got {self.dims!r}")
        if self.collision not in COLLISION_RULES:
            raise ValueError(
                f"collision must be one of {COLLISION_RULES}, got {self.collision!r}"
            )
        object.__setattr__(self, "tick_reward", finite_number("tick_reward", self.tick_reward))
        object.__setattr__(self, "win_reward", finite_number("win_reward", self.win_reward))
        # PLE: percent_round_int(width, 0.047), numpy's round-half-even; width only.
        object.__setattr__(self, "radius", int(np.round(0.047 * self.width)))
        # Thrust impulse and creep top speed are both 0.25 * width, never height.
        object.__setattr__(self, "speed", 0.25 * self.width)
        # PLE's forced clock returns 1000.0 / fps ms and the game divides by 1000.0.
        object.__setattr__(self, "dt", (1000.0 / self.fps) / 1000.0)

    @property
    def size(self) -> tuple[int, ...]:
        """(D,) the board's size per axis: (W,), (W, H) or (W, H, depth)."""
        return (self.width, self.height, self.depth)[:self.dims]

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

    @property
    def player_max(self) -> np.ndarray:
        """(D,) upper clamp of the player's position, size - 2r per axis, e.g. (W - 2r,
        H - 2r); the lower one is 0."""
        return np.array([n - 2 * self.radius for n in self.size], float)

    @property
    def creep_max(self) -> np.ndarray:
        """(D,) upper clamp of a creep centre, size - r per axis; the lower one is r."""
        return np.array([n - self.radius for n in self.size], float)

    @property
    def spawn_range(self) -> tuple[float, float]:
        """Creep spawn interval, used for every axis: PLE draws x from the height range too
        (one `uniform(lo, hi, size=D)` call); a one-axis board has no height and uses W."""
        top = self.height if self.dims >= 2 else self.width
        return 1.5 * self.radius, top - 1.5 * self.radius

    @property
    def start(self) -> tuple[float, ...]:
        """(D,) the player's position after a deal: the board centre, as floats."""
        return tuple(n / 2 for n in self.size)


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
