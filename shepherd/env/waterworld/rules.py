"""WaterWorld's constants, as PLE derives them from the board size (docs/waterworld.md),
for D = 1, 2 or 3 axes (D = 2 is PLE's game; docs/dimensions.md)."""

from __future__ import annotations

from dataclasses import dataclass, field, fields

import numpy as np

from shepherd.checks import finite_number, positive_int
from shepherd.env.actions import DIMS, AxisActions
from shepherd.env.waterworld.spawn import MIN_PLAYER_DISTANCE

#: Per-step velocity decay on an axis that did not touch a wall (independent of dt).
FRICTION = 0.975

#: pygame's float -> int conversion for Rect coordinates: "round" (pygame >= 2.3, half away
#: from zero) or "trunc" (pygame <= 2.2 and PLE's own pygame 1.9 era).
COLLISION_RULES = ("round", "trunc")


@dataclass(frozen=True)
class Rules(AxisActions):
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
            raise ValueError(f"collision must be one of {COLLISION_RULES}, got {self.collision!r}")
        object.__setattr__(self, "tick_reward", finite_number("tick_reward", self.tick_reward))
        object.__setattr__(self, "win_reward", finite_number("win_reward", self.win_reward))
        # PLE: percent_round_int(width, 0.047), numpy's round-half-even; width only.
        object.__setattr__(self, "radius", radius_of(self.width))
        check_board(self.width, self.height, self.dims, self.depth)
        # Thrust impulse and creep top speed are both 0.25 * width, never height.
        object.__setattr__(self, "speed", 0.25 * self.width)
        # PLE's forced clock returns 1000.0 / fps ms and the game divides by 1000.0.
        object.__setattr__(self, "dt", (1000.0 / self.fps) / 1000.0)

    def arguments(self) -> dict:
        """The arguments these rules were made of, as `Rules` and `WaterWorld` take them."""
        return {f.name: getattr(self, f.name) for f in fields(self) if f.init}

    @property
    def size(self) -> tuple[int, ...]:
        """(D,) the board's size per axis: (W,), (W, H) or (W, H, depth)."""
        return (self.width, self.height, self.depth)[: self.dims]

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


def radius_of(width: int) -> int:
    """r, the radius of the player and of every creep: PLE's percent_round_int(width,
    0.047), numpy's round-half-even; it follows the width alone."""
    return int(np.round(0.047 * width))


# ------------------------------------------------------------------ the smallest boards
# Boards too small for PLE's rules: the player or a creep does not fit, or the creep draw
# never ends. PLE draws a creep centre uniformly in [1.5r, T - 1.5r] on every axis (T is
# the height, the width on a one-axis board) and draws it again while it is under 1.5 px
# from the player, with no limit. It is drawn with the player at the start on every deal
# and, when r >= 1, wherever the player is when it catches a creep (with r = 0 pygame's
# 0 x 0 rects never collide, so nothing is ever caught). If from one of those positions
# every point of the spawn box is within 1.5 px, the draw loops forever.


def _spawn_box(width: int, height: int, dims: int) -> tuple[float, float]:
    """(a, b), a <= b: the interval a creep centre is drawn in on every axis (PLE's
    uniform(1.5r, T - 1.5r) lands between its bounds even when T < 3r)."""
    r = radius_of(width)
    top = height if dims >= 2 else width
    lo, hi = 1.5 * r, top - 1.5 * r
    return min(lo, hi), max(lo, hi)


def _unfit_axis(width: int, height: int, dims: int, depth: int) -> str | None:
    """The first size argument under 2r, where the player's and a creep's 2r x 2r box do
    not fit (the player's positions [0, size - 2r] and a creep's [r, size - r] are empty)."""
    r = radius_of(width)
    for name, size in zip(("width", "height", "depth"), (width, height, depth)[:dims]):
        if size < 2 * r:
            return name
    return None


def _farthest_squared(player, a: float, b: float) -> float:
    """The squared distance from `player` (D floats) to the farthest corner of the spawn
    box [a, b]^D."""
    return sum(max((p - a) ** 2, (p - b) ** 2) for p in player)


def _stall_position(width: int, height: int, dims: int, depth: int) -> list | None:
    """A position where a creep is drawn and no spawn point lies 1.5 px or more from the
    player (bar a set of probability 0), so that PLE's redraw never stops; or None.

    The positions: the start on every deal, and if r >= 1 every player position, the box
    [0, size - 2r] per axis. Over that box the farthest corner is nearest with the player
    as close to the spawn box's centre as the box allows, axis by axis. A spawn box of
    one point (T = 3r) stalls only when that point is under 1.5 px away; a true box also
    when its farthest corner is exactly 1.5 px away, as then only a corner is far enough.
    """
    r = radius_of(width)
    a, b = _spawn_box(width, height, dims)
    sizes = (width, height, depth)[:dims]
    positions = [[n / 2 for n in sizes]]  # the start
    if r >= 1:
        centre = (a + b) / 2
        positions.append([min(max(centre, 0.0), n - 2 * r) for n in sizes])
    limit = MIN_PLAYER_DISTANCE**2
    for p in positions:
        far = _farthest_squared(p, a, b)
        if (far < limit) if a == b else (far <= limit):
            return p
    return None


def board_fault(width: int, height: int, dims: int = 2, depth: int = 48) -> str | None:
    """What makes a board unplayable under PLE's rules, or None: "fit" (a size under 2r)
    or "spawn" (a creep draw can loop forever)."""
    if _unfit_axis(width, height, dims, depth):
        return "fit"
    if _stall_position(width, height, dims, depth) is not None:
        return "spawn"
    return None


def _working_values(name: str, width: int, height: int, dims: int, depth: int) -> str:
    """The values of size argument `name` that make a playable board with the others
    fixed, e.g. "at least 3" or "4-5 or at least 9".

    Past the scanned bound nothing changes: for the height (or a one-axis width, where
    r <= 0.047 W + 0.5) past 3r + 3 the spawn box is wider than 3 px, so its farthest
    corner is over 1.5 px from any point; past H/2 + 2r the player's depth range holds the
    box's centre, so a larger depth changes nothing for r >= 1 (with r = 0 only the start
    counts, and a depth over 3 puts every z far enough from it).
    """
    r = radius_of(width)
    bound = {"width": 8, "height": 3 * r + 4, "depth": max(height // 2 + 2 * r + 2, 4)}[name]
    sizes = {"width": width, "height": height, "depth": depth}
    good = [v for v in range(1, bound + 1) if board_fault(**{**sizes, name: v}, dims=dims) is None]
    if not good or good[-1] != bound:
        return ""
    tail = bound
    while tail - 1 in good:
        tail -= 1
    runs: list[list[int]] = []
    for v in good[: good.index(tail)]:
        if runs and v == runs[-1][1] + 1:
            runs[-1][1] = v
        else:
            runs.append([v, v])
    parts = [f"{lo}" if lo == hi else f"{lo}-{hi}" for lo, hi in runs]
    return ", ".join(parts) + " or " * bool(parts) + f"at least {tail}"


def check_board(width: int, height: int, dims: int = 2, depth: int = 48) -> None:
    """Raise ValueError, naming the size argument, what was given and the values that
    work, if the board is too small for PLE's rules (see `board_fault`)."""
    fault = board_fault(width, height, dims, depth)
    if fault is None:
        return
    r = radius_of(width)
    sizes = dict(zip(("width", "height", "depth")[:dims], (width, height, depth)))
    if fault == "fit":
        name = _unfit_axis(width, height, dims, depth)
        why = (
            f"the player and the creeps are {2 * r} px boxes (2r, r = round(0.047 * "
            f"width) = {r}) and {name}={sizes[name]} cannot hold one"
        )
    else:
        name = "width" if dims == 1 else "height"
        a, b = _spawn_box(width, height, dims)
        where = ", ".join(f"{p:g}" for p in _stall_position(width, height, dims, depth))
        why = (
            f"a creep could never be placed: its centre is drawn in [{a:g}, {b:g}] on "
            f"every axis, again while under {MIN_PLAYER_DISTANCE:g} px from the player, "
            f"and with the player at ({where}) every such point is that close"
        )
    given = ", ".join(f"{k}={v}" for k, v in sizes.items())
    fixed = ", ".join(f"{k}={v}" for k, v in sizes.items() if k != name)
    values = _working_values(name, width, height, dims, depth)
    fix = f"{name} must be {values}" if values else f"no {name} works"
    raise ValueError(
        f"{name}: board {given} (dims={dims}) is too small: {why}; {fix}"
        + (f" with {fixed}" if fixed else "")
    )
