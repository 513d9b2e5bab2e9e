"""Ids that share one table by translation: Q_k(s, v, a) = Q(k - s, v, a).

A Shepherd's K Ids differ only in where their goal cell lies. Away from the walls the
game is the same everywhere, so the value of reaching cell k from cell s depends on the
offset k - s (and the velocity), not on k and s themselves. Tying the Ids' tables by
that offset keeps every Id and every update of `shepherd.agents.ids` (each Id still learns
from every transition, cumulant 1 where s' reaches its goal) but stores them in one
(V, A, O) table with O = (2N - 1)^D offsets: each entry is then learned from every
position the player passes through, not only from one cell, which is what makes fine
grids learn as fast as coarse ones. The walls are where the assumption fails (a thrust
into a wall stops the player), so the table is also indexed by the walls the player's
cell touches: per axis low edge, interior or high edge, 3^D contexts.

Offsets are numbered row-major over (2N - 1)^D with the zero offset in the middle. A cell
c with bins (b_1..b_D) has the padded index P(c) = sum_d b_d M^(D - d), M = 2N - 1, so the
offset from s to k is P(k) - P(s) + P(centre): one subtraction on flat indices.
"""

from __future__ import annotations

import functools

import numpy as np

from shepherd.agents.grid import Grid
from shepherd.agents.ids import bootstrap, init_q
from shepherd.agents.tables import KernelLayout, Rule, Transitions, Watched


class OffsetIndex:
    """Flat offset indices between the cells of an N^D grid.

    Attributes:
        num_offsets: O = (2N - 1)^D.
        padded: (K,) P(c) of every cell c.
        centre: the index of the zero offset.
        wall_context: (K,) which walls each cell touches, in 0..3^D - 1.
    """

    def __init__(self, grid: Grid):
        n, d = grid.bins, grid.dims
        self.bins, self.dims, self.width = n, d, 2 * n - 1
        self.num_offsets = self.width**d
        bins = np.stack(np.unravel_index(np.arange(grid.num_cells), (n,) * d), axis=1)
        place = self.width ** np.arange(d - 1, -1, -1)
        self.padded = bins @ place  # (K,)
        # each grid row's N goals lie side by side in O: the kernels' windows start here
        self.row_starts = np.ascontiguousarray(self.padded[::n])
        self.centre = int((n - 1) * place.sum())
        self._bins = bins
        self._view = None  # (q, its window view), see `windows`
        # per axis 0 on the low edge, 1 inside, 2 on the high edge (N = 1: one context)
        side = (bins > 0).astype(np.intp) + (bins == n - 1) if n > 1 else 0 * bins
        self.num_contexts = 3**d
        self.wall_context = side @ (3 ** np.arange(d - 1, -1, -1))  # (K,)

    def offsets(self, goals: np.ndarray, cells: np.ndarray) -> np.ndarray:
        """Offset index of goal cells (E, C) seen from cells (E,): (E, C)."""
        return self.padded[goals] - self.padded[cells][:, None] + self.centre

    def all_goals(self, cells: np.ndarray) -> np.ndarray:
        """(E,) cells -> (E, K) the offset of every goal cell, in cell order."""
        return self.padded[None, :] - self.padded[cells][:, None] + self.centre

    def window_starts(self, cells: np.ndarray) -> tuple[np.ndarray, ...]:
        """(E,) cells -> D arrays (E,): where each cell's window of goals starts per axis."""
        return tuple((self.bins - 1 - self._bins[cells]).T)

    def windows(self, q: np.ndarray) -> np.ndarray:
        """A writable strided view of q (E, V, A, O) as (E, V, A, (N,)^D, (N,)^D): window
        start per axis, then the window's cells; element [.., t, c] is offset t + c."""
        if self._view is None or self._view[0] is not q:
            grid = q.reshape(q.shape[:3] + (self.width,) * self.dims)
            axes = tuple(range(3, 3 + self.dims))
            view = np.lib.stride_tricks.sliding_window_view(
                grid, (self.bins,) * self.dims, axis=axes, writeable=True
            )
            self._view = (q, view)
        return self._view[1]

    def window(self, cell: int) -> tuple[slice, ...]:
        """Slices of the (2N - 1,)^D offset grid that hold the K goals seen from `cell`,
        in cell order: the one-run fast path, a view instead of a gather."""
        n = self.bins
        return tuple(slice(n - 1 - b, 2 * n - 1 - b) for b in self._bins[cell].tolist())


def shared_td_update(q: np.ndarray, batch: Transitions, rule: Rule, index: OffsetIndex) -> None:
    """`shepherd.agents.ids.td_update` for K Ids stored by offset, in place (the numpy
    reference; `shepherd.agents.backend` runs it or the compiled kernel).

    For goal k of run e (o = offset of k from the cell of s, o' = from the cell of s'):
        y_k = 1 if k is the cell of s' else gamma * boot(q[e, v', :, o']),
        q[e, v, a, o] += alpha * (y_k - q[e, v, a, o]).

    Args:
        q: (E, V, A, O) shared tables, updated in place.
        batch: (B,) ints: the player's velocity row v (rows_tm1) and cell (cells_tm1) at
            s, the action, the same at s' (rows_t, cells_t); runs (default all, in order);
            a_star for target "combined".
        rule: alpha, gamma and the target.
        index: the grid's offsets.
    """
    vel, actions, next_vel, next_cell, cell, runs, a_star = batch
    alpha, gamma, target = rule.alpha, rule.gamma, rule.target
    if runs is None:
        runs = np.arange(q.shape[0])
    if len(runs) == 0:  # every transition masked out (e.g. all boards were re-dealt)
        return
    if len(runs) == 1:
        e, c, c_next = int(runs[0]), int(cell[0]), int(next_cell[0])
        grid_shape = (-1,) + (index.width,) * index.dims
        at_next = q[e, int(next_vel[0])].reshape(grid_shape)[(slice(None),) + index.window(c_next)]
        a = None if a_star is None else int(a_star[0])
        y = bootstrap(at_next.reshape(len(at_next), -1), target, a).reshape(-1)  # (K,)
        y *= gamma
        y[c_next] = 1.0
        row = q[e, int(vel[0]), int(actions[0])].reshape(grid_shape[1:])[index.window(c)]
        row += alpha * (y.reshape(row.shape) - row)  # row is a view into q
        return
    # gather each run's K goals as one (N,)^D window of its offset grid, through a
    # strided view: flat index arrays would move 4 x more data
    win = index.windows(q)  # (E, V, A, N^D window starts, N^D window cells), a view
    starts, next_starts = index.window_starts(cell), index.window_starts(next_cell)
    at_next = win[(runs, next_vel, slice(None)) + next_starts]  # (B, A, N, .., N)
    y = bootstrap(at_next.reshape(at_next.shape[:2] + (-1,)), target, a_star)  # (B, K)
    y *= gamma
    y[np.arange(len(runs)), next_cell] = 1.0
    at = (runs, vel, actions) + starts
    old = win[at].reshape(len(runs), -1)
    y -= old
    y *= alpha
    old += y
    win[at] = old.reshape(win[at].shape)


def shared_td_update_n(q: np.ndarray, batch: Transitions, rule: Rule, index: OffsetIndex) -> None:
    """`shared_td_update` with an m-step target (`shepherd.agents.nstep`), in place.

    For goal k, the h-step target G_k^h = powers[i] for the first i < h with reached[i]
    == k, else powers[h] * boot(q[e, vel_after[h - 1], :, offset of k from
    reached[h - 1]]); y_k is G_k^m, or with `rule.best` max over h = 1..m of G_k^h.

    Args:
        batch: cells_tm1, rows_tm1, actions (B,) the cell, velocity row and action m
            steps back; cells_t (reached), rows_t (vel_after) (m, B) the cells and
            velocity rows of the m states after.
        rule: alpha, powers (>= m + 1,) gamma^i in q's dtype (`nstep.powers`), the
            target and best.
    """
    cell, vel, actions, runs = batch.cells_tm1, batch.rows_tm1, batch.actions, batch.runs
    reached, vel_after = np.asarray(batch.cells_t), np.asarray(batch.rows_t)
    powers, target = rule.powers, rule.target
    if runs is None:
        runs = np.arange(q.shape[0])
    if len(runs) == 0:
        return
    m = len(reached)
    win = index.windows(q)  # (E, V, A, N^D window starts, N^D window cells), a view
    b = np.arange(len(runs))

    def horizon(h: int) -> np.ndarray:  # (B, K) the h-step targets
        starts = index.window_starts(reached[h - 1])
        at_next = win[(runs, vel_after[h - 1], slice(None)) + starts]
        y = bootstrap(at_next.reshape(at_next.shape[:2] + (-1,)), target)
        y *= powers[h]
        for i in range(h - 1, -1, -1):  # backwards: the first reach in the window wins
            y[b, reached[i]] = powers[i]
        return y

    y = horizon(m)
    for h in range(1, m) if rule.best else ():
        np.maximum(y, horizon(h), out=y)
    at = (runs, vel, actions) + index.window_starts(cell)
    old = win[at].reshape(len(runs), -1)
    y -= old
    y *= q.dtype.type(rule.alpha)
    old += y
    win[at] = old.reshape(win[at].shape)


class SharedTable(Watched):
    """K Ids in one table by offset: q (E, 3^D V, A, O), the rows the player's velocity
    cell within the wall context of its cell, the columns the goals' offsets from it
    (`shepherd.agents.tables.Table`).

    Args:
        grid: the Shepherd's grid (its cells are the goals).
        velocity_cells: V, 1 without velocity bins.
        num_runs, num_actions: E and A.
        value, dtype: the initial Q-value and Q's dtype.
    """

    WATCHED = frozenset({"q"})

    def __init__(self, grid: Grid, velocity_cells, num_runs, num_actions, value, dtype):
        self.index = OffsetIndex(grid)
        self.context = self.index.wall_context * velocity_cells  # (K,), plus the velocity cell
        self.num_rows = self.index.num_contexts * velocity_cells
        self.num_columns = self.index.num_offsets
        self.q = init_q(
            num_runs, self.num_rows, num_actions, self.num_columns, value, np.dtype(dtype)
        )
        index = self.index  # the numpy updates of this index (`tables.Table`)
        self.reference = functools.partial(shared_td_update, index=index)
        self.reference_n = functools.partial(shared_td_update_n, index=index)
        self._layout = KernelLayout(
            True, index.centre, index.bins, self.context, index.padded, index.row_starts
        )

    def rows(self, cells: np.ndarray, velocity_cells: np.ndarray | None) -> np.ndarray:
        """(B,) the velocity cell plus the wall context of the player's cell."""
        if velocity_cells is None:
            return self.context[cells]
        return velocity_cells + self.context[cells]

    def columns(self, goal_cells: np.ndarray, cells: np.ndarray) -> np.ndarray:
        """(B, C) each goal's offset from the player's cell."""
        return self.index.offsets(goal_cells, cells)

    def layout(self) -> KernelLayout:
        return self._layout
