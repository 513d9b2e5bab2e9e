"""WaterWorld's constants, as PLE derives them from the board size (FACTS.md sections 1-8)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from shepherd.checks import finite_number, positive_int

#: PLE's action set, in the order `getActionSet()` returns it: [K_w, K_a, K_d, K_s, None].
ACTION_NAMES = ("up", "left", "right", "down", "noop")
NUM_ACTIONS = len(ACTION_NAMES)

#: Unit thrust per action index, (A, 2) as (dx, dy); screen y grows downward.
THRUST = np.array([[0.0, -1.0], [-1.0, 0.0], [1.0, 0.0], [0.0, 1.0], [0.0, 0.0]])

#: Per-step velocity decay on an axis that did not touch a wall (independent of dt).
FRICTION = 0.975

#: pygame's float -> int conversion for Rect coordinates: "round" (pygame >= 2.3, half away
#: from zero) or "trunc" (pygame <= 2.2 and PLE's own pygame 1.9 era).
COLLISION_RULES = ("round", "trunc")


@dataclass(frozen=True)
class Rules:
    """A validated WaterWorld configuration and the constants PLE derives from it.

    Args:
        width, height: board size in pixels (PLE's defaults: 48 x 48).
        num_creeps: creeps on the board at all times (PLE's default 3; the paper uses 8).
        fps: frames per second; dt = (1000 / fps) / 1000 s, exactly as PLE's forced clock.
        collision: Rect rounding rule, one of COLLISION_RULES.
        tick_reward: added to the score every step (PLE's `rewards["tick"]`, default 0).
        win_reward: added on the step that removes the last green creep (PLE's +5).
    """

    width: int = 48
    height: int = 48
    num_creeps: int = 3
    fps: int = 30
    collision: str = "round"
    tick_reward: float = 0.0
    win_reward: float = 5.0
    radius: int = field(init=False)
    speed: float = field(init=False)
    dt: float = field(init=False)

    def __post_init__(self):
        for name in ("width", "height", "num_creeps", "fps"):
            object.__setattr__(self, name, positive_int(name, getattr(self, name)))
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
    def player_max(self) -> np.ndarray:
        """(2,) upper clamp of the player's position, (W - 2r, H - 2r); the lower one is 0."""
        return np.array([self.width - 2 * self.radius, self.height - 2 * self.radius], float)

    @property
    def creep_max(self) -> np.ndarray:
        """(2,) upper clamp of a creep centre, (W - r, H - r); the lower one is r."""
        return np.array([self.width - self.radius, self.height - self.radius], float)

    @property
    def spawn_range(self) -> tuple[float, float]:
        """Creep spawn interval, used for both axes: PLE draws x from the height range too."""
        return 1.5 * self.radius, self.height - 1.5 * self.radius

    @property
    def start(self) -> tuple[float, float]:
        """The player's position after a deal: the board centre, as floats."""
        return self.width / 2, self.height / 2


def check_actions(actions: np.ndarray) -> np.ndarray:
    """Return `actions` as an int array, or raise ValueError if any is outside 0..4."""
    arr = np.asarray(actions)
    if arr.dtype.kind not in "iu":
        if arr.dtype.kind == "f" and np.all(np.isfinite(arr)) and np.all(arr == np.round(arr)):
            arr = arr.astype(np.int64)
        else:
            raise ValueError(f"action must be an integer in 0..{NUM_ACTIONS - 1}, got {actions!r}")
    if arr.size and (arr.min() < 0 or arr.max() >= NUM_ACTIONS):
        raise ValueError(
            f"action must be in 0..{NUM_ACTIONS - 1} {ACTION_NAMES}, got {actions!r}"
        )
    return arr
