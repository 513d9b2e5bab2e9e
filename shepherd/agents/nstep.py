"""n-step targets for the all-goals update: the last n states of every run in a ring.

With one-step targets an Id's value spreads one state per visit. An n-step target for Id k
of the transition at time t, once s_{t+n} is known, is

    y_k = gamma^i                        if s_{t+i+1} is the first state within the
                                         window to reach k's goal (its episode ends there),
    y_k = gamma^n boot_k(s_{t+n})        if none of s_{t+1..t+n} reaches it,

the sum of discounted cumulants along the window plus the discounted bootstrap. It is
applied to (s_t, a_t) of every Id at once. Uncorrected: the actions in the window are the
behaviour policy's (the field's argmax, plus exploration), not each Id's greedy one, so
the target is biased for Q* off-policy (no importance weights, no trace cutting); n = 1
is Q-learning's target exactly.

A board re-deal (a transition the agent is told is not valid) ends every window open in
that run: their transitions are updated with the shorter horizon left, bootstrapping at
the last state before the re-deal; the re-dealt transition itself is skipped, as with
n = 1. Transitions still open when a run stops are never updated.

`n_step_max`: the target is instead the max over the horizons h = 1..n of the h-step
targets, y_k = max_h G_k^h (optimality tightening, He et al. 2017). The player's moves
do not depend on the creeps, so the return an Id's goal got along the window is one a
policy can get (up to the grid's aliasing): with Q below Q*, each G_k^h is too, and the
max is the tightest of these bounds. An Id whose goal the behaviour headed away from
keeps its one-step target, instead of being pulled down by a window spent elsewhere.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from shepherd.checks import positive_int


class Window(NamedTuple):
    """Transitions to update now: of runs `runs` (B,), started at ring slot `start`, with
    horizon `m` (1..n) steps, so the reached cells are at slots start+1..start+m and the
    bootstrap at slot start+m (all mod n + 1)."""

    runs: np.ndarray
    start: int
    m: int


def check_n_step(n_step, target: str) -> int:
    """n >= 1; n > 1 only with a "max" or "mean" target ("combined" would need the
    combined agent's action at s_{t+n}, which a one-step learn call does not have)."""
    n = positive_int("n_step", n_step)
    if n > 1 and target == "combined":
        raise ValueError(
            "n_step > 1 needs target 'max' or 'mean', got target 'combined' "
            "(its action at s_{t+n} is not kept)"
        )
    return n


def powers(gamma: float, n: int, dtype) -> np.ndarray:
    """(n + 1,) gamma^i in Q's dtype, computed in float64 and rounded once (power 1 is
    gamma itself, as the one-step update multiplies by it)."""
    return (float(gamma) ** np.arange(n + 1)).astype(dtype)


class NStepRing:
    """The last n + 1 states (as R tables' rows and cells) and actions of E runs.

    Each `push` of one step's transitions returns the windows to update now: the
    transitions whose n-th next state has just arrived, and at a re-deal all the run's
    open ones with the horizon they have. Runs step together, so the ring's slot is the
    step count mod n + 1 for all; each run keeps its own count of open transitions.

    Args:
        n: the horizon, >= 1.
        num_tables: R (the Shepherds of a stack, 1 for one).
        num_runs: E.
    """

    def __init__(self, n: int, num_tables: int, num_runs: int):
        self.n = positive_int("n_step", n)
        self.slots = n + 1
        self.rows = np.zeros((self.slots, num_tables, num_runs), np.intp)
        self.cells = np.zeros((self.slots, num_tables, num_runs), np.intp)
        self.actions = np.zeros((self.slots, num_runs), np.intp)
        self.open = np.zeros(num_runs, np.intp)  # transitions of each run not yet updated
        self.t = 0  # steps pushed

    def push(self, rows_tm1, cells_tm1, actions, rows_t, cells_t, valid) -> list[Window]:
        """Record a step: rows_* and cells_* (R, E) of s and s', actions (E,), valid (E,)
        bool or None (all). Returns the windows due, oldest first within a run."""
        here, nxt = self.t % self.slots, (self.t + 1) % self.slots
        self.t += 1
        # s is also the last step's s' (unless that was re-dealt): writing it again is
        # harmless and keeps a run whose window just restarted right
        self.rows[here], self.cells[here] = rows_tm1, cells_tm1
        self.rows[nxt], self.cells[nxt] = rows_t, cells_t
        self.actions[here] = actions
        due = []
        if valid is not None and not np.all(valid):
            cut = ~np.asarray(valid, bool)
            # the cut runs' open transitions, oldest (longest horizon) first, ending at s
            for age in range(self.n - 1, 0, -1):
                runs = np.flatnonzero(cut & (self.open >= age))
                if len(runs):
                    due.append(Window(runs, (here - age) % self.slots, age))
            self.open[cut] = 0
            grow = ~cut
        else:
            grow = None
        if grow is None:
            self.open += 1
            full = np.flatnonzero(self.open == self.n)
        else:
            self.open[grow] += 1
            full = np.flatnonzero(grow & (self.open == self.n))
        if len(full):
            self.open[full] -= 1
            due.append(Window(full, (nxt - self.n) % self.slots, self.n))
        return due

    def gather(self, window: Window, table: slice | int = slice(None)):
        """A window's arrays for tables `table`: rows and cells of s_t, actions (B,),
        rows and cells (m, ..., B) of s_{t+1..t+m}."""
        runs, start, m = window
        at = [(start + i) % self.slots for i in range(m + 1)]
        rows_tm1 = self.rows[at[0], table][..., runs]
        cells_tm1 = self.cells[at[0], table][..., runs]
        actions = self.actions[at[0], runs]
        rows_after = self.rows[at[1:], table][..., runs]
        reached = self.cells[at[1:], table][..., runs]
        return rows_tm1, cells_tm1, actions, rows_after, reached
