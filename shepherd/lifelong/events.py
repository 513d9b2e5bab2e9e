"""The events of a run's life: one change of the task or the agent at a given step, typed.

An event's `step` is the first step, counted from 0, played under its change. The harness
reads and checks a config's event lists (`shepherd.harness.events`) and hands this layer
`Event`s; nothing here reads a config. The changes:

- task, WaterWorld: `Swap` (green and red swap meaning: the creeps are shown in the other
  colour, so a green one costs -1 and a red one pays +1 and clears the round);
  `NumCreeps` (every board is re-dealt with that many creeps; tabular agents only).
- task, goal tasks: `MazeMap` (another map of the same size switched in: a wall opened or
  closed, the goal or start cells moved).
- agent (kinds shepherd and multi): `Add` (a Shepherd at a resolution, with a priority, an
  optional red weight, and silent or not: it starts fresh at the step, or has learned from
  every transition since step 0, unheard), `Remove`, `Priorities`, `Weights` (green,
  red, or one red weight per member), `Swap` (the agent is told the colours swapped) and
  `Attention` (the Ids whose cell centres lie in a box, in fractions of the grid per axis,
  weigh `value` times; with `resolution`, only that Shepherd's).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import ClassVar


@dataclass(frozen=True)
class Swap:
    """Task: green and red swap meaning. Agent: the agent is told they did."""

    what: ClassVar[str] = "swap"


@dataclass(frozen=True)
class NumCreeps:
    """Every board re-dealt with `count` creeps."""

    count: int
    what: ClassVar[str] = "num_creeps"


@dataclass(frozen=True)
class MazeMap:
    """The goal task's map switched to `rows` (R rows of C cells: 0, 1, "g", "r", "c")."""

    rows: tuple[tuple, ...]
    what: ClassVar[str] = "maze_map"


@dataclass(frozen=True)
class Add:
    """A Shepherd of `resolution` joins with `priority` (its red weight the composition's
    when None); a `silent` one is made at step 0 and learns unheard until the step."""

    resolution: int
    priority: float = 1.0
    red_weight: float | None = None
    silent: bool = False
    what: ClassVar[str] = "add"


@dataclass(frozen=True)
class Remove:
    """The first member Shepherd of `resolution` leaves."""

    resolution: int
    what: ClassVar[str] = "remove"


@dataclass(frozen=True)
class Priorities:
    """One priority per member Shepherd, in order."""

    values: tuple[float, ...]
    what: ClassVar[str] = "priorities"


@dataclass(frozen=True)
class Weights:
    """Creep weights set on every member (None: unchanged); `reds` one red weight per
    member, in order."""

    green: float | None = None
    red: float | None = None
    reds: tuple[float, ...] | None = None
    what: ClassVar[str] = "weights"


@dataclass(frozen=True)
class Attention:
    """The attention of the Ids whose cell centres lie in the box [low, high] (D numbers
    each, fractions of the grid per axis) multiplied by `value`, on every member or the
    one of `resolution`."""

    value: float
    low: tuple[float, ...]
    high: tuple[float, ...]
    resolution: int | None = None
    what: ClassVar[str] = "attention"


Change = Swap | NumCreeps | MazeMap | Add | Remove | Priorities | Weights | Attention


@dataclass(frozen=True)
class Event:
    """One checked event: its first step, its scope ("task" or "agent"), its change and
    `written`, the event as the config wrote it as canonical JSON (a record for the stored
    files; nothing here reads it)."""

    step: int
    scope: str
    change: Change
    written: str = field(repr=False)

    @property
    def what(self) -> str:
        """The change's name: swap, num_creeps, maze_map, add, remove, priorities,
        weights or attention."""
        return self.change.what

    @property
    def label(self) -> str:
        """A short label for figures and tables, e.g. "swap@75000", "add N23@25000"."""
        c = self.change
        if isinstance(c, Add):
            how = " silent" if c.silent else ""
            return f"add N{c.resolution}{how}@{self.step}"
        if isinstance(c, Remove):
            return f"remove N{c.resolution}@{self.step}"
        if isinstance(c, NumCreeps):
            return f"{c.count} creeps@{self.step}"
        if isinstance(c, Swap) and self.scope == "agent":
            return f"told swap@{self.step}"
        return f"{self.what}@{self.step}"

    def detail(self) -> str:
        """The event as written, as canonical JSON."""
        return self.written
