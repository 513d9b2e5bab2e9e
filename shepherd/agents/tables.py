"""The one interface a Shepherd's K Ids are stored behind: dense (`ids.DenseTable`) or
shared by offset (`shared_ids.SharedTable`).

Both keep the Q-values of all K Ids of E runs in one array q (E, rows, A, columns). The
Ids' values at the player's state are q[e, row, :, column of each goal]; a Shepherd finds
the row from the player's cell and velocity cell, the columns from the goals' cells, and
updates every Id from a batch of transitions given as rows and cells. What a row and a
column are is the table's own business: dense, the state and the goal's cell; shared, the
velocity and wall context and the goal's offset from the player.
"""

from __future__ import annotations

import weakref
from typing import NamedTuple, Protocol

import numpy as np


class Watched:
    """An object whose assignments to the names in WATCHED mark its watchers stale (a
    Shepherd's learning settings and weights, a table's q), so that a compiled stack
    (`shepherd.agents.fast.fused.FusedStack`) re-reads what it packed only after a change
    to one of its own Shepherds, with one flag test a step instead of every setting."""

    WATCHED: frozenset = frozenset()

    def __setattr__(self, name: str, value) -> None:
        if name in self.WATCHED:
            for watcher in self.__dict__.get("_watchers", ()):
                watcher.stale = True
        object.__setattr__(self, name, value)

    def watch(self, watcher) -> None:
        """Set `watcher.stale = True` at every later assignment of a WATCHED name; the
        watcher is held weakly (a stack rebuilt on add or remove is let go)."""
        if "_watchers" not in self.__dict__:
            object.__setattr__(self, "_watchers", weakref.WeakSet())
        self._watchers.add(watcher)


class Transitions(NamedTuple):
    """B transitions (s, a, s') to update every Id from, as a table indexes them.

    rows_tm1, actions: (B,) the table row of s (dense: the state; shared: the velocity
        context) and the action taken there;
    rows_t, cells_t: (B,) the row of s' and the player's cell at s' (the Id whose goal s'
        reaches); for an n-step update (m, B), those of s_{t+1..t+m};
    cells_tm1: (B,) the player's cell at s (None: all 0, for a dense table, which does
        not read it);
    runs: (B,) which runs of q (E, ...) they belong to (None: all E, in order);
    a_star: (B,) the combined agent's greedy action at s' (target "combined"), else None.
    """

    rows_tm1: np.ndarray
    actions: np.ndarray
    rows_t: np.ndarray
    cells_t: np.ndarray
    cells_tm1: np.ndarray | None = None
    runs: np.ndarray | None = None
    a_star: np.ndarray | None = None


class Rule(NamedTuple):
    """How the Ids learn from `Transitions`: the learning rate alpha, the discount gamma and
    the bootstrap target (`shepherd.agents.ids.TARGETS`); for an n-step update also
    powers, (>= m + 1,) gamma^i in Q's dtype (`shepherd.agents.nstep.powers`), and best:
    the target is the max over the horizons 1..m."""

    alpha: float
    gamma: float
    target: str = "max"
    powers: np.ndarray | None = None
    best: bool = False


class KernelLayout(NamedTuple):
    """How the compiled kernels (`shepherd.agents.fast.fused`) find a table's columns.

    shared: columns are offsets; centre: the zero offset's index; width: goals per grid
    row's window (dense: K, one window of all columns); contexts, padded: (K,) each
    cell's wall context (times V) and padded index (zeros for dense); starts: where
    each grid row's window of goals starts (dense: [0]).
    """

    shared: bool
    centre: int
    width: int
    contexts: np.ndarray
    padded: np.ndarray
    starts: np.ndarray


class Table(Protocol):
    """K Ids' Q-values, q (E, num_rows, A, num_columns).

    `reference` and `reference_n` are the numpy updates of this layout, functions of
    (q, Transitions, Rule) that update q in place (`shepherd.agents.ids.td_update`,
    `shepherd.agents.shared_ids.shared_td_update` and their n-step forms); the compiled
    ones read `layout()` instead (`shepherd.agents.backend` picks which runs).
    """

    q: np.ndarray
    num_rows: int
    num_columns: int
    reference: object
    reference_n: object

    def rows(self, cells: np.ndarray, velocity_cells: np.ndarray | None) -> np.ndarray:
        """(B,) the player's cells and velocity cells (None: no velocity bins) -> (B,)
        the rows of q that hold the Ids' values at those states."""

    def columns(self, goal_cells: np.ndarray, cells: np.ndarray) -> np.ndarray:
        """(B, C) goals' cells seen from the player's cells (B,) -> (B, C) their columns."""

    def layout(self) -> KernelLayout:
        """The compiled kernels' description of the columns (made once)."""
