"""Where the point and the goals of a batch of observations fall per grid, once per observation."""

from __future__ import annotations

import functools

import numpy as np

from shepherd.agents.grid import Grid, GridStack
from shepherd.env.view import WorldView
from shepherd.env.waterworld.spaces import waterworld_view


def as_view(obs, dims: int = 2) -> WorldView:
    """A `WorldView` as it is, or (E, obs) WaterWorld observations read as one (views)."""
    return obs if isinstance(obs, WorldView) else waterworld_view(obs, dims)


class Placement:
    """Where the point and the goals (creeps) of one `WorldView` fall, per grid.

    Made once per observation and shared by every Shepherd that looks at it: the
    observation of step t serves acting at t, learning at t (as s') and at t + 1 (as s).
    With a GridStack, the first cells asked of any of its grids places the points on all.
    """

    def __init__(self, view: WorldView, stack: GridStack | None = None):
        self.view, self.stack = view, stack
        self._cells: dict[int, np.ndarray] = {}
        self._weights: dict[tuple, np.ndarray] = {}
        self.memo: dict[tuple, np.ndarray] = {}  # what a Shepherd derives, by (what, id)

    @property
    def num_runs(self) -> int:
        return self.view.num_runs

    # computed on first use: the compiled path (`shepherd.agents.fast.fused`) reads the view
    @functools.cached_property
    def points(self) -> np.ndarray:
        """(E, 1 + G, D) the point's position, then the goals'."""
        return np.concatenate([self.view.point[:, None], self.view.goals], axis=1)

    @property
    def good(self) -> np.ndarray:
        """(E, G) whether each goal is good (a green creep)."""
        return self.view.good

    def cells(self, grid: Grid) -> np.ndarray:
        """(E, 1 + G) cells on `grid`: column 0 the point's (the state), then the goals'."""
        key = id(grid)
        if key not in self._cells:
            if self.stack is not None and any(g is grid for g in self.stack.grids):
                # every grid of the stack in a single pass
                for g, cells in zip(self.stack.grids, self.stack.cells(self.points)):
                    self._cells[id(g)] = cells
            else:
                self._cells[key] = grid.cells(self.points)
        return self._cells[key]

    def velocity_cells(self, grid: Grid) -> np.ndarray:
        """(E,) the point's velocity cell on `grid`."""
        key = ("velocity", id(grid))
        if key not in self._cells:
            self._cells[key] = grid.cells(self.view.velocity)
        return self._cells[key]

    def weights(self, green: float, red: float, red_scale: str = "fixed") -> np.ndarray:
        """(E, G) each goal's weight, `green` if good, else `red`; with red_scale
        "green_share", red times the run's number of good goals / G."""
        key = (green, red, red_scale)
        if key not in self._weights:
            good = self.view.good
            if red_scale == "green_share":
                share = good.sum(axis=1) / good.shape[1]  # (E,) float64
                red = red * share[:, None]
            self._weights[key] = np.where(good, green, red)
        return self._weights[key]


class PlacementCache:
    """The Placements of the last two observations seen (s and s' of a step), matched by
    their contents.

    Not by identity: a game that refills one observation buffer in place hands the same
    array every step, and a match by identity then served the cells of a past step. The
    key is the observation's bytes: one memcpy and one memcmp (a few hundred ns for a
    run, ~2 us for a hundred), cheaper than numpy's element-wise comparison at one run,
    and exact. A Placement is built from a copy of what it was given, so a refill of the
    game's buffer cannot change it afterwards either. WaterWorld observations are copied
    into the buffer of the Placement evicted (least recently used, so never s or s' of
    the call at hand), whose views are made once: a view costs ~8 numpy calls to make,
    a refill two. A Placement from the cache is therefore valid until two others have
    been asked for since; callers use it within one act or learn.
    """

    def __init__(self, stack: GridStack | None = None, dims: int = 2):
        self.stack, self.dims = stack, dims
        # most recently used first: (bytes, layout, Placement, flag columns of its buffer)
        self._recent: list[tuple] = []

    def __call__(self, obs) -> Placement:
        """(E, obs) WaterWorld observations or a `WorldView` -> its Placement."""
        if isinstance(obs, WorldView):
            arrays = (obs.point, obs.velocity, obs.goals, obs.good)
            data = b"".join(a.tobytes() for a in arrays)
            layout = tuple((a.shape, a.dtype) for a in arrays)
        else:
            data, layout = obs.tobytes(), (obs.shape, obs.dtype)
        recent = self._recent
        for i, entry in enumerate(recent):
            if entry[0] == data and entry[1] == layout:  # the bytes first: they differ soonest
                if i:
                    recent.insert(0, recent.pop(i))
                return entry[2]
        flags = None
        if isinstance(obs, WorldView):
            view = obs.copy()
        elif len(recent) == 2 and recent[1][1] == layout:
            _, _, evicted, flags = recent[1]
            view = evicted.view
            # refill the evicted copy: two assignments (~0.5 us each at one run), where a
            # fresh view costs ~8 numpy calls and np.copyto twice an assignment's overhead
            view.point.base[...] = obs
            view.good[...] = flags
        else:  # a copy that owns its (E, obs) buffer, which the refill above reuses
            buffer = np.array(obs, ndmin=2)
            view = waterworld_view(buffer, self.dims)
            flags = buffer[:, 2 * self.dims :: 1 + self.dims]  # nonzero is good
        self._recent = [(data, layout, Placement(view, self.stack), flags)] + recent[:1]
        return self._recent[0][2]
