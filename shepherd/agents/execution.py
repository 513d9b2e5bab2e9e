"""How Shepherds compute their field and learn: one fused numba stack, or each Shepherd on
its own through `shepherd.agents.backend` (which runs numpy or numba, by `kernels`).

Every path gives the same bits (`shepherd.agents.fast.kernels` says how), so the choice
changes the speed only:
- fused (`FusedStack`): numba, and the Shepherds fit one stack (one number of axes and Q
  dtype); not while any Shepherd has attention weights, which only the per-Shepherd paths
  apply (an n-step stack learns fused whatever the attention: learning does not read it);
- each Shepherd on its own: the field by `backend.field`, the update by `backend.td_update`.

The learn step is three calls deep, each with one job: the agent's `learn` places s and
s' (`Shepherd.learn`, `MultiShepherd.learn`, `TiledShepherd.learn`); `learn` here picks the
path and bundles each table's transitions (`tables.Transitions`) and settings
(`tables.Rule`); `backend.td_update` runs the table's numpy reference or the compiled
kernel (a fused stack's `learn` is one compiled call for every Shepherd).
`ShepherdExecution` serves one Shepherd; `StackExecution` a MultiShepherd's or a
TiledShepherd's Shepherds.
"""

from __future__ import annotations

import numpy as np

from shepherd.agents import backend
from shepherd.agents.backend import mean_fields, weighted_sum  # noqa: F401 (their home before)
from shepherd.agents.fast.fused import FusedStack
from shepherd.agents.nstep import NStepRing, Window
from shepherd.agents.placement import Placement
from shepherd.agents.tables import Rule, Transitions


def _ring(shepherds: list) -> NStepRing | None:
    """The n-step ring of Shepherds that learn together (None: n = 1, the one-step path)."""
    n = {(s.n_step, s.n_step_max) for s in shepherds}
    if len(n) > 1:
        raise ValueError(
            f"Shepherds that learn together need one n_step and n_step_max, got {sorted(n)}"
        )
    n = n.pop()[0]
    return None if n == 1 else NStepRing(n, len(shepherds), shepherds[0].num_runs)


def listed(valid) -> np.ndarray | None:
    """(E,) bool or None -> the runs to learn from, (B,), or None for all of them."""
    return None if valid is None or np.all(valid) else np.flatnonzero(valid)


def transitions(shepherd, before, after, actions, runs, a_star, everyone) -> Transitions:
    """The Shepherd's one-step bundle of the listed runs (None: all, `everyone` (E,)):
    its table's rows and the player's cells at s and s' (`Placement`s), the actions (E,)."""
    grid = shepherd.grid
    batch = Transitions(
        shepherd.rows(before),
        actions,
        shepherd.rows(after),
        after.cells(grid)[:, 0],
        before.cells(grid)[:, 0],
        everyone,
        a_star,
    )
    if runs is None:
        return batch
    a_star = None if a_star is None else a_star[runs]
    return Transitions(*(p[runs] for p in batch[:5]), runs, a_star)


def window_transitions(ring: NStepRing, window: Window, table: int) -> Transitions:
    """The n-step bundle of one window of the ring, for table `table` of it."""
    rows_tm1, cells_tm1, actions, rows_after, reached = ring.gather(window, table)
    return Transitions(rows_tm1, actions, rows_after, reached, cells_tm1, window.runs)


def rule(shepherd) -> Rule:
    """The Shepherd's learning settings as they are now (a decision's discount changes
    gamma between calls, `shepherd.agents.decisions`)."""
    return Rule(shepherd.alpha, shepherd.gamma, shepherd.target)


def n_step_rule(shepherd) -> Rule:
    return Rule(
        shepherd.alpha, shepherd.gamma, shepherd.target, shepherd.powers(), shepherd.n_step_max
    )


class _Execution:
    """What both executions share: the Shepherds, their ring and fused stack, and learning."""

    def __init__(self, shepherds: list, kernels: str):
        self.shepherds = shepherds
        self.ring = _ring(shepherds)  # first: it checks the Shepherds have one n_step
        self._fused = backend.fused_stack(shepherds, kernels)
        self._everyone = np.arange(shepherds[0].num_runs)

    @property
    def fused(self) -> FusedStack | None:
        """The fused stack when it can run now, else None."""
        return self._fused if self._fused is not None and self._fused.usable else None

    def learn(self, before: Placement, after: Placement, actions, valid, a_star) -> None:
        """Every Id of every Shepherd from (s, a, s') of the runs where `valid` (None: all).
        a_star: the combined agent's greedy action at s' (target "combined")."""
        ring, fused = self.ring, self._fused
        if ring is not None and fused is not None:  # the ring and the updates in one call
            fused.refresh().push_learn(ring, before, after, actions, valid)
            return
        actions = np.asarray(actions, np.intp)
        if ring is not None:  # record (s, a, s') of every Shepherd, update the windows due
            s_tm1, s_t = self._ring_entries(before), self._ring_entries(after)
            for window in ring.push(s_tm1[0], s_tm1[1], actions, s_t[0], s_t[1], valid):
                for r, shepherd in enumerate(self.shepherds):
                    batch = window_transitions(ring, window, r)
                    backend.td_update_n(
                        shepherd.table, batch, n_step_rule(shepherd), shepherd.kernels
                    )
            return
        runs, fused = None if valid is None else listed(valid), self.fused
        if fused is not None:
            fused.learn(before, after, actions, runs, a_star)
            return
        for shepherd in self.shepherds:
            own = a_star
            if own is None and shepherd.target == "combined":  # its own greedy action
                own = shepherd.field_at(after).argmax(axis=1)
            batch = transitions(shepherd, before, after, actions, runs, own, self._everyone)
            backend.td_update(shepherd.table, batch, rule(shepherd), shepherd.kernels)

    def _ring_entries(self, placement: Placement) -> tuple[np.ndarray, np.ndarray]:
        """(R, E) every Shepherd's rows and cells of a Placement, as the ring keeps them."""
        rows = np.stack([s.rows(placement) for s in self.shepherds])
        return rows, np.stack([placement.cells(s.grid)[:, 0] for s in self.shepherds])


class ShepherdExecution(_Execution):
    """One Shepherd's field and update, on the path its `kernels` pick."""

    def __init__(self, shepherd):
        super().__init__([shepherd], shepherd.kernels)
        self.shepherd = shepherd
        self._unit_priority = np.ones(1)

    def field(self, placement: Placement) -> np.ndarray:
        """(E, A) the Shepherd's Q-field."""
        fused = self.fused
        if fused is not None:
            return fused.field(placement, self._unit_priority)
        return backend.field(self.shepherds, None, placement, self.shepherd.kernels)


class StackExecution(_Execution):
    """A MultiShepherd's Shepherds (with their priorities, fixed until the next add or
    remove): their fields, combined or side by side, and their updates.

    Args:
        shepherds: the Shepherds; where the stack does not fuse, each computes on its own
            kernels.
        priorities: (R,) float64.
        kernels: how the combined field is summed when the stack does not fuse.
        groups: (R,) how many Shepherds in turn are the tilings of one member
            (`shepherd.agents.tiles`), whose mean field `fields` gives; None: one each.
    """

    def __init__(self, shepherds: list, priorities: np.ndarray, kernels: str, groups=None):
        super().__init__(shepherds, kernels)
        self.priorities, self.kernels = priorities, kernels
        self.groups = groups
        self._group_starts = None if groups is None else np.cumsum([0, *groups])
        self._priority_rows: tuple = (None, None)

    def combined(self, placement: Placement) -> np.ndarray:
        """(E, A) the prioritized sum of the fields: one sum over every Shepherd's creeps in
        turn, of weight x priority x Q."""
        fused = self.fused
        if fused is not None:
            return fused.field(placement, self.priorities)
        return backend.field(
            self.shepherds, self.priorities, placement, self.kernels, self._priority_row
        )

    def _priority_row(self, num_creeps: int) -> np.ndarray:
        """(R C,) each Shepherd's priority repeated over its creeps, made once per C."""
        if self._priority_rows[0] != num_creeps:
            self._priority_rows = (num_creeps, np.repeat(self.priorities, num_creeps))
        return self._priority_rows[1]

    def fields(self, placement: Placement) -> np.ndarray:
        """(E, R, A) every Shepherd's own field (with `groups`: every member's, the mean
        of its tilings')."""
        fused = self.fused
        if fused is not None:
            fields = fused.fields(placement)
        else:
            fields = np.stack([s.field_at(placement) for s in self.shepherds], axis=1)
        if self.groups is None:
            return fields
        return mean_fields(fields, self.groups, self.kernels, self._group_starts)

    def candidates(self, placement: Placement, order: np.ndarray, tolerance: float) -> np.ndarray:
        """(E, A) bool: the actions left after each Shepherd in `order` keeps those within
        `tolerance` of its best (the lexicographic combination)."""
        fused = self.fused
        if fused is not None and self.groups is None:
            return fused.lexicographic(placement, order, tolerance)
        fields = self.fields(placement)  # with groups: each member's mean field
        return backend.lexicographic(fields, order, tolerance, self.kernels)
