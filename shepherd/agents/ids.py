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

from shepherd.agents.grid import Grid
from shepherd.agents.tables import KernelLayout, Rule, Transitions, Watched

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
    if target == "max":  # the ufunc's reduce: ndarray.max adds a Python wrapper's call
        return np.maximum.reduce(q_t, axis=-2)
    if target == "mean":
        return q_t.mean(axis=-2)
    if target == "combined":
        if a_star is None:
            raise ValueError("target 'combined' needs the combined agent's action a_star")
        return q_t[a_star].copy() if q_t.ndim == 2 else q_t[np.arange(len(q_t)), a_star]
    raise ValueError(f"target must be one of {TARGETS}, got {target!r}")


def td_update(q: np.ndarray, batch: Transitions, rule: Rule) -> None:
    """Update every Id of every listed run from one transition per run, in place (the
    numpy reference; `shepherd.agents.backend` runs it or the compiled kernel).

    For Id k of run e:  y_k = c_k + d_k * boot_k(s_t),  with c_k = 1, d_k = 0 if k is the
    Id whose goal s_t reaches (cells_t[b]) and c_k = 0, d_k = gamma otherwise; then
    q[e, s_tm1, a_tm1, k] += alpha * (y_k - q[e, s_tm1, a_tm1, k]).

    Args:
        q: (E, S, A, K) Q-values, updated in place.
        batch: (B,) states s (rows_tm1), actions, states s' (rows_t) and the Id whose goal
            cell s' is in (cells_t: for a Shepherd, the cell of s'); runs (default all E,
            in order); a_star for target "combined".
        rule: alpha, gamma and the target, one of TARGETS.
    """
    s_tm1, a_tm1, s_t, goal_t, _, runs, a_star = batch
    alpha, gamma, target = rule.alpha, rule.gamma, rule.target
    if runs is None:
        runs = np.arange(q.shape[0])
    if len(runs) == 1:  # one run: basic indexing on views is several times cheaper
        a = None if a_star is None else a_star.item(0)
        td_update_run(  # item(0): one call where int(x[0]) makes a numpy scalar first
            q[runs.item(0)],
            s_tm1.item(0),
            a_tm1.item(0),
            s_t.item(0),
            goal_t.item(0),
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


def td_update_n(q: np.ndarray, batch: Transitions, rule: Rule) -> None:
    """`td_update` with an m-step target (`shepherd.agents.nstep`), in place.

    For Id k, the h-step target G_k^h = powers[i] for the first i < h with reached[i] ==
    k (its goal reached at s_{t+i+1}), else powers[h] * boot_k(s_after[h - 1]); y_k is
    G_k^m, or with `rule.best` max over h = 1..m of G_k^h.

    Args:
        q: (E, S, A, K).
        batch: rows_tm1, actions (B,) the state and action m steps back; rows_t (m, B)
            the states s_{t+1..t+m} (s_after), cells_t (m, B) their goal cells (reached).
        rule: alpha, powers (>= m + 1,) gamma^i in q's dtype (`nstep.powers`), the
            target (not "combined") and best.
    """
    s_tm1, a_tm1 = batch.rows_tm1, batch.actions
    s_after, reached = np.asarray(batch.rows_t), np.asarray(batch.cells_t)
    runs, powers, target = batch.runs, rule.powers, rule.target
    if runs is None:
        runs = np.arange(q.shape[0])
    if len(runs) == 0:
        return
    m = len(reached)
    rows = np.arange(len(runs))

    def horizon(h: int) -> np.ndarray:  # (B, K) the h-step targets
        y = bootstrap(q[runs, s_after[h - 1]], target)
        y *= powers[h]
        for i in range(h - 1, -1, -1):  # backwards: the first reach in the window wins
            y[rows, reached[i]] = powers[i]
        return y

    y = horizon(m)
    for h in range(1, m) if rule.best else ():
        np.maximum(y, horizon(h), out=y)
    q_tm1 = q[runs, s_tm1, a_tm1]  # (B, K)
    y -= q_tm1
    y *= q.dtype.type(rule.alpha)
    q_tm1 += y
    q[runs, s_tm1, a_tm1] = q_tm1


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
    reference = staticmethod(td_update)
    reference_n = staticmethod(td_update_n)

    def __init__(self, grid: Grid, velocity_cells, num_runs, num_actions, value, dtype):
        k = grid.num_cells
        self.num_rows, self.num_columns = k * velocity_cells, k
        self.velocity_cells = velocity_cells
        self.q = init_q(num_runs, self.num_rows, num_actions, k, value, np.dtype(dtype))
        zeros = np.zeros(k, np.intp)
        self._layout = KernelLayout(False, 0, k, zeros, zeros, np.zeros(1, np.intp))

    def rows(self, cells: np.ndarray, velocity_cells: np.ndarray | None) -> np.ndarray:
        """(B,) the state: the cell, times V plus the velocity cell."""
        if velocity_cells is None:
            return cells
        return cells * self.velocity_cells + velocity_cells

    def columns(self, goal_cells: np.ndarray, cells: np.ndarray) -> np.ndarray:
        """(B, C) each goal's own Id: its cell."""
        return goal_cells

    def layout(self) -> KernelLayout:
        """One window of all K columns from column 0, no offsets."""
        return self._layout
