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

from typing import NamedTuple, Protocol

import numpy as np

#: [n]: bumped whenever a `Watched` attribute is assigned anywhere in the process, so a
#: compiled stack (`shepherd.agents.fast.fused.FusedStack`) re-reads what it packed only
#: after a change, with one integer compare a step instead of every Shepherd's settings.
CHANGES = [0]


class Watched:
    """An object whose assignments to the names in WATCHED bump CHANGES (a Shepherd's
    learning settings and weights, a table's q)."""

    WATCHED: frozenset = frozenset()

    def __setattr__(self, name: str, value) -> None:
        if name in self.WATCHED:
            CHANGES[0] += 1
        object.__setattr__(self, name, value)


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
    """K Ids' Q-values, q (E, num_rows, A, num_columns)."""

    q: np.ndarray
    num_rows: int
    num_columns: int

    def rows(self, cells: np.ndarray, velocity_cells: np.ndarray | None) -> np.ndarray:
        """(B,) the player's cells and velocity cells (None: no velocity bins) -> (B,)
        the rows of q that hold the Ids' values at those states."""

    def columns(self, goal_cells: np.ndarray, cells: np.ndarray) -> np.ndarray:
        """(B, C) goals' cells seen from the player's cells (B,) -> (B, C) their columns."""

    def update(
        self,
        rows_tm1: np.ndarray,
        cells_tm1: np.ndarray,
        actions: np.ndarray,
        rows_t: np.ndarray,
        cells_t: np.ndarray,
        alpha: float,
        gamma: float,
        target: str,
        a_star: np.ndarray | None,
        runs: np.ndarray,
        kernels: str,
    ) -> None:
        """Update every Id of runs `runs` (B,) from (s, a, s'), given as (B,) rows and
        cells of s and s' and the actions, in place (`shepherd.agents.ids.td_update`)."""

    def layout(self) -> KernelLayout:
        """The compiled kernels' description of the columns."""
