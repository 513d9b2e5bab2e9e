"""All-goals Q-learning: K Ids in one array, every Id updated from every transition.

Each Id is a tabular Q-learner with its own goal, a cell of the grid (Horde: Sutton et al.
2011; HRA: van Seijen et al. 2017). From a transition (s, a, s') the Id whose goal cell is
reached by s' gets cumulant 1 and discount 0 (its task ends there); every other Id gets
cumulant 0 and discount gamma. All K Ids of all E runs are updated by one vectorised call.

Memory layout: q is (E, S, A, K), Ids innermost. Every access of a step touches one state:
the update reads q[e, s'] (A x K, for the bootstrap) and writes q[e, s, a] (K); acting reads
q[e, s] (A x K) at the creeps' Ids. With K innermost each of these is one contiguous block,
so a run-step moves A x K contiguous floats instead of A x K scattered ones.
"""

from __future__ import annotations

import numpy as np

from shepherd.agents.fast import kernels as compiled
from shepherd.agents.grid import Grid
from shepherd.agents.tables import KernelLayout, Watched

#: Bootstrap targets: `max` (Q-learning, the paper's equation), `mean` (HRA's choice, an
#: average over actions), `combined` (the action the combined agent would take at s':
#: Multi-Advisor RL, Laroche et al. 2017).
TARGETS = ("max", "mean", "combined")


def check_target(target: str) -> str:
    if target not in TARGETS:
        raise ValueError(f"target must be one of {TARGETS}, got {target!r}")
    return target


def init_q(
    num_runs: int,
    num_states: int,
    num_actions: int,
    num_ids: int,
    value: float = 0.0,
    dtype=np.float32,
) -> np.ndarray:
    """(E, S, A, K) Q-values, all `value`."""
    return np.full((num_runs, num_states, num_actions, num_ids), value, dtype=dtype)


def bootstrap(q_t: np.ndarray, target: str, a_star=None) -> np.ndarray:
    """Q-values at s' -> the bootstrap value per Id: (E, A, K) -> (E, K), or (A, K) -> (K,)
    for one run. Always a new array (the caller updates it in place).

    Args:
        q_t: the Ids' Q-values at the next state, one (A, K) block per run.
        target: one of TARGETS.
        a_star: the combined agent's action at s', (E,) or an int, for target "combined".
    """
    if target == "max":
        return q_t.max(axis=-2)
    if target == "mean":
        return q_t.mean(axis=-2)
    if target == "combined":
        if a_star is None:
            raise ValueError("target 'combined' needs the combined agent's action a_star")
        return q_t[a_star].copy() if q_t.ndim == 2 else q_t[np.arange(len(q_t)), a_star]
    raise ValueError(f"target must be one of {TARGETS}, got {target!r}")


def td_update(
    q: np.ndarray,
    s_tm1: np.ndarray,
    a_tm1: np.ndarray,
    s_t: np.ndarray,
    goal_t: np.ndarray,
    alpha: float,
    gamma: float,
    target: str = "max",
    a_star: np.ndarray | None = None,
    runs: np.ndarray | None = None,
    kernels: str = "numpy",
) -> None:
    """Update every Id of every run from one transition per run, in place.

    For Id k of run e:  y_k = c_k + d_k * boot_k(s_t),  with c_k = 1, d_k = 0 if k is the
    Id whose goal s_t reaches (goal_t[e]) and c_k = 0, d_k = gamma otherwise; then
    q[e, s_tm1, a_tm1, k] += alpha * (y_k - q[e, s_tm1, a_tm1, k]).

    Args:
        q: (E, S, A, K) Q-values, updated in place.
        s_tm1, a_tm1, s_t: (B,) the transitions of the updated runs.
        goal_t: (B,) the Id whose goal cell s_t is in (for a Shepherd, the cell of s_t).
        alpha, gamma: learning rate and discount.
        target: bootstrap, one of TARGETS; a_star: (B,) actions for "combined".
        runs: (B,) which runs of q the transitions belong to (default: all E, in order).
        kernels: "numpy" (this code, the reference) or "numba" (`shepherd.agents.fast.kernels`, the
            same arithmetic compiled).
    """
    if runs is None:
        runs = np.arange(q.shape[0])
    if kernels == "numba":  # one run of K goal columns from column 0 (`kernels.td_update`)
        num_ids, zero = q.shape[3], zeros_for(len(runs))
        compiled.td_update(
            q,
            runs,
            s_tm1,
            a_tm1,
            s_t,
            zero,
            goal_t,
            zero[:1],
            num_ids,
            zeros_for(num_ids),
            0,
            q.dtype.type(alpha),
            q.dtype.type(gamma),
            compiled.TARGET_CODES[target],
            zero if a_star is None else a_star,
        )
        return
    if len(runs) == 1:  # one run: basic indexing on views is several times cheaper
        a = None if a_star is None else int(a_star[0])
        td_update_run(
            q[int(runs[0])],
            int(s_tm1[0]),
            int(a_tm1[0]),
            int(s_t[0]),
            int(goal_t[0]),
            alpha,
            gamma,
            target,
            a,
        )
        return
    rows = np.arange(len(runs))
    y = bootstrap(q[runs, s_t], target, a_star)  # (B, K)
    y *= gamma
    y[rows, goal_t] = 1.0  # the Id that reached its goal: cumulant 1, discount 0
    q_tm1 = q[runs, s_tm1, a_tm1]  # (B, K)
    y -= q_tm1
    y *= alpha
    q_tm1 += y
    q[runs, s_tm1, a_tm1] = q_tm1


def td_update_run(
    q: np.ndarray,
    s_tm1: int,
    a_tm1: int,
    s_t: int,
    goal_t: int,
    alpha: float,
    gamma: float,
    target: str = "max",
    a_star: int | None = None,
) -> None:
    """`td_update` for one run: q is (S, A, K), the transition is four ints."""
    y = bootstrap(q[s_t], target, a_star)  # q[s_t] is an (A, K) view
    y *= gamma
    y[goal_t] = 1.0
    q_tm1 = q[s_tm1, a_tm1]  # (K,), a view: updated in place
    y -= q_tm1
    y *= alpha
    q_tm1 += y


def td_update_n(
    q: np.ndarray,
    s_tm1: np.ndarray,
    a_tm1: np.ndarray,
    s_after: np.ndarray,
    reached: np.ndarray,
    alpha: float,
    powers: np.ndarray,
    target: str = "max",
    runs: np.ndarray | None = None,
    kernels: str = "numpy",
    best: bool = False,
) -> None:
    """`td_update` with an m-step target (`shepherd.agents.nstep`), in place.

    For Id k, the h-step target G_k^h = powers[i] for the first i < h with reached[i] ==
    k (its goal reached at s_{t+i+1}), else powers[h] * boot_k(s_after[h - 1]); y_k is
    G_k^m, or with `best` max over h = 1..m of G_k^h.

    Args:
        q: (E, S, A, K); s_tm1, a_tm1: (B,) the state and action m steps back.
        s_after: (m, B) the states s_{t+1..t+m}; reached: (m, B) their goal cells.
        powers: (>= m + 1,) gamma^i in q's dtype (`nstep.powers`).
    """
    s_after, reached = np.asarray(s_after), np.asarray(reached)
    if runs is None:
        runs = np.arange(q.shape[0])
    if len(runs) == 0:
        return
    m = len(reached)
    if kernels == "numba":
        num_ids, zero = q.shape[3], zeros_for(len(runs))
        compiled.td_update_n(
            q,
            runs,
            s_tm1,
            a_tm1,
            s_after,
            zero,
            reached,
            zero[:1],
            num_ids,
            zeros_for(num_ids),
            0,
            q.dtype.type(alpha),
            powers,
            compiled.TARGET_CODES[target],
            bool(best),
        )
        return
    rows = np.arange(len(runs))

    def horizon(h: int) -> np.ndarray:  # (B, K) the h-step targets
        y = bootstrap(q[runs, s_after[h - 1]], target)
        y *= powers[h]
        for i in range(h - 1, -1, -1):  # backwards: the first reach in the window wins
            y[rows, reached[i]] = powers[i]
        return y

    y = horizon(m)
    for h in range(1, m) if best else ():
        np.maximum(y, horizon(h), out=y)
    q_tm1 = q[runs, s_tm1, a_tm1]  # (B, K)
    y -= q_tm1
    y *= q.dtype.type(alpha)
    q_tm1 += y
    q[runs, s_tm1, a_tm1] = q_tm1


_ZEROS: dict[int, np.ndarray] = {}


def zeros_for(length: int) -> np.ndarray:
    """(length,) intp zeros, made once per length (read-only)."""
    if length not in _ZEROS:
        _ZEROS[length] = np.zeros(length, np.intp)
        _ZEROS[length].flags.writeable = False
    return _ZEROS[length]


class DenseTable(Watched):
    """K Ids each with its own rows: q (E, S, A, K), S = K V states (the player's cell
    times its velocity cell), one column per goal cell (`shepherd.agents.tables.Table`).

    Args:
        grid: the Shepherd's grid of K cells (the goals and, times V, the states).
        velocity_cells: V, 1 without velocity bins.
        num_runs, num_actions: E and A.
        value, dtype: the initial Q-value and Q's dtype.
    """

    WATCHED = frozenset({"q"})

    def __init__(self, grid: Grid, velocity_cells, num_runs, num_actions, value, dtype):
        k = grid.num_cells
        self.num_rows, self.num_columns = k * velocity_cells, k
        self.velocity_cells = velocity_cells
        self.q = init_q(num_runs, self.num_rows, num_actions, k, value, np.dtype(dtype))

    def rows(self, cells: np.ndarray, velocity_cells: np.ndarray | None) -> np.ndarray:
        """(B,) the state: the cell, times V plus the velocity cell."""
        if velocity_cells is None:
            return cells
        return cells * self.velocity_cells + velocity_cells

    def columns(self, goal_cells: np.ndarray, cells: np.ndarray) -> np.ndarray:
        """(B, C) each goal's own Id: its cell."""
        return goal_cells

    def update(
        self,
        rows_tm1,
        cells_tm1,
        actions,
        rows_t,
        cells_t,
        alpha,
        gamma,
        target,
        a_star,
        runs,
        kernels,
    ) -> None:
        """`td_update`: the states s, s' and the Id whose goal is s' cell."""
        td_update(
            self.q, rows_tm1, actions, rows_t, cells_t, alpha, gamma, target, a_star, runs, kernels
        )

    def update_n(
        self, rows_tm1, cells_tm1, actions, rows_after, reached, alpha, powers, target, runs,
        kernels, best,
    ):  # fmt: skip
        """`td_update_n`: the state m steps back, the states and goal cells after it."""
        td_update_n(
            self.q, rows_tm1, actions, rows_after, reached, alpha, powers, target, runs,
            kernels, best,
        )  # fmt: skip

    def layout(self) -> KernelLayout:
        """One window of all K columns from column 0, no offsets."""
        k = self.num_columns
        return KernelLayout(
            False, 0, k, np.zeros(k, np.intp), np.zeros(k, np.intp), np.zeros(1, np.intp)
        )
