"""Which path Shepherds compute on: numpy, numba per Shepherd, or one fused numba stack.

The one place that chooses. Every path gives the same bits (`shepherd.agents.fast.kernels`
says how), so the choice changes the speed only:
- fused (`FusedStack`): numba, and the Shepherds fit one stack (one number of axes and Q dtype);
  not while any Shepherd has attention weights, which only the per-Shepherd paths apply;
- numba per Shepherd: the field by `kernels.add_field`, the update by `kernels.td_update`;
- numpy: the reference.
`ShepherdExecution` serves one Shepherd; `StackExecution` a MultiShepherd's, which falls
back on each Shepherd's own when it cannot fuse.
"""

from __future__ import annotations

import numpy as np

from shepherd.agents.fast import kernels as compiled
from shepherd.agents.fast.fused import FusedStack
from shepherd.agents.nstep import NStepRing
from shepherd.agents.placement import Placement


def weighted_sum(w: np.ndarray, q_s: np.ndarray) -> np.ndarray:
    """w (E, C) and q_s (E, C, A) -> (E, A) float64 sum over c of w_c q_c, added left to
    right (numpy adds a non-innermost axis in order; a BLAS matmul would not say in which
    order): the sum `shepherd.agents.fast.kernels.add_field` computes, bit for bit."""
    return (w[:, :, None] * q_s).sum(axis=1)


def mean_fields(fields: np.ndarray, sizes, kernels: str = "numpy", starts=None) -> np.ndarray:
    """(E, R', A) the fields of every tiling of R members, member r's `sizes[r]` side by
    side -> (E, R, A) each member's mean field: its tilings' fields added in order, / T_r
    (`kernels.mean_groups` computes the same, bit for bit). starts: the (R + 1,) cumulative
    sizes from 0, if the caller keeps them."""
    out = np.empty((fields.shape[0], len(sizes), fields.shape[2]))
    if kernels == "numba":
        compiled.mean_groups(fields, np.cumsum([0, *sizes]) if starts is None else starts, out)
        return out
    start = 0
    for r, size in enumerate(sizes):  # R resolutions, a handful
        total = fields[:, start].copy()
        for t in range(start + 1, start + size):  # in order: no pairwise sum at T >= 8
            total += fields[:, t]
        out[:, r] = total / size
        start += size
    return out


def _fused_stack(shepherds: list, kernels: str) -> FusedStack | None:
    fits = kernels == "numba" and FusedStack.fits(shepherds)
    return FusedStack(shepherds) if fits else None


class ShepherdExecution:
    """One Shepherd's field and update, on the path its `kernels` pick."""

    def __init__(self, shepherd):
        self.shepherd = shepherd
        self._fused = _fused_stack([shepherd], shepherd.kernels)
        self._unit_priority = np.ones(1)
        self.ring = _ring([shepherd])

    @property
    def fused(self) -> FusedStack | None:
        """The fused stack when it can run now, else None."""
        return self._fused if self._fused is not None and self._fused.usable else None

    def field(self, placement: Placement) -> np.ndarray:
        """(E, A) the Shepherd's Q-field."""
        fused, shepherd = self.fused, self.shepherd
        if fused is not None:
            return fused.field(placement, self._unit_priority)
        if shepherd.kernels == "numba":
            out = compiled.empty_field(shepherd.num_runs, shepherd.rules.num_actions)
            add_field(out, shepherd, placement, 1.0)
            return out
        return weighted_sum(*shepherd.field_terms(placement))

    def learn(self, before: Placement, after: Placement, actions, valid, a_star) -> None:
        """Every Id from (s, a, s') of the runs where `valid` (None: all)."""
        if self.ring is not None:
            learn_n(self.ring, [self.shepherd], self._fused, before, after, actions, valid)
            return
        fused = self.fused
        if fused is not None:
            runs = None if valid is None or np.all(valid) else np.flatnonzero(valid)
            fused.learn(before, after, actions, runs, a_star)
            return
        self.shepherd.update(before, after, actions, valid, a_star)


def _ring(shepherds: list) -> NStepRing | None:
    """The n-step ring of Shepherds that learn together (None: n = 1, the one-step path)."""
    n = {(s.n_step, s.n_step_max) for s in shepherds}
    if len(n) > 1:
        raise ValueError(
            f"Shepherds that learn together need one n_step and n_step_max, got {sorted(n)}"
        )
    n = n.pop()[0]
    return None if n == 1 else NStepRing(n, len(shepherds), shepherds[0].num_runs)


def learn_n(ring: NStepRing, shepherds: list, fused, before, after, actions, valid) -> None:
    """n-step learning: record (s, a, s') of every Shepherd in the ring, then update the
    windows due. On the fused stack whenever there is one, attention or not (learning does
    not read it), so a run's windows always go through one path."""
    if fused is not None:  # the ring and the updates in one compiled call
        fused.refresh().push_learn(ring, before, after, actions, valid)
        return
    entries = [s.ring_entries(p) for p in (before, after) for s in shepherds]
    r = len(shepherds)
    rows_tm1, cells_tm1 = (np.stack(x) for x in zip(*entries[:r]))
    rows_t, cells_t = (np.stack(x) for x in zip(*entries[r:]))
    for window in ring.push(rows_tm1, cells_tm1, np.asarray(actions), rows_t, cells_t, valid):
        for r, shepherd in enumerate(shepherds):
            shepherd.update_n(ring, window, r)


def add_field(out: np.ndarray, shepherd, placement: Placement, priority: float) -> None:
    """out (E, A) += priority x the Shepherd's field, compiled (`kernels.add_field`)."""
    w, rows, cols = shepherd.field_index(placement)
    compiled.add_field(out, shepherd.q, rows, cols, w, priority)


class StackExecution:
    """A MultiShepherd's Shepherds (with their priorities, fixed until the next add or
    remove): their fields, combined or side by side, and their updates.

    Args:
        shepherds: the Shepherds; where the stack does not fuse, each computes on its own
            path (`field_at`, `learn_at`).
        priorities: (R,) float64.
        kernels: how the combined field is summed when the stack does not fuse.
        groups: (R,) how many Shepherds in turn are the tilings of one member
            (`shepherd.agents.tiles`), whose mean field `fields` gives; None: one each.
    """

    def __init__(self, shepherds: list, priorities: np.ndarray, kernels: str, groups=None):
        self.shepherds, self.priorities, self.kernels = shepherds, priorities, kernels
        self.ring = _ring(shepherds)  # first: it checks the stack has one n_step
        self.groups = groups
        self._group_starts = None if groups is None else np.cumsum([0, *groups])
        self._fused = _fused_stack(shepherds, kernels)
        self._priority_rows: tuple = (None, None)

    @property
    def fused(self) -> FusedStack | None:
        return self._fused if self._fused is not None and self._fused.usable else None

    def combined(self, placement: Placement) -> np.ndarray:
        """(E, A) the prioritized sum of the fields: one sum over every Shepherd's creeps in
        turn, of weight x priority x Q."""
        fused = self.fused
        if fused is not None:
            return fused.field(placement, self.priorities)
        first = self.shepherds[0]
        if self.kernels == "numba":
            out = compiled.empty_field(first.num_runs, first.rules.num_actions)
            for shepherd, priority in zip(self.shepherds, self.priorities.tolist()):
                add_field(out, shepherd, placement, priority)
            return out
        terms = [s.field_terms(placement) for s in self.shepherds]
        # the Shepherds' creeps side by side, weights x priority
        w = np.concatenate([t[0] for t in terms], axis=1)
        w *= self._priority_row(terms[0][0].shape[1])
        return weighted_sum(w, np.concatenate([t[1] for t in terms], axis=1))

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
        kernels = "numpy" if fused is None else "numba"
        return mean_fields(fields, self.groups, kernels, self._group_starts)

    def candidates(self, placement: Placement, order: np.ndarray, tolerance: float) -> np.ndarray:
        """(E, A) bool: the actions left after each Shepherd in `order` keeps those within
        `tolerance` of its best (the lexicographic combination)."""
        fused = self.fused
        if fused is not None and self.groups is None:
            return fused.lexicographic(placement, order, tolerance)
        fields = self.fields(placement)  # with groups: each member's mean field
        candidates = np.ones(fields[:, 0].shape, bool)
        if fused is not None:
            compiled.lexicographic(fields, order, float(tolerance), candidates)
            return candidates
        for r in order:
            f = np.where(candidates, fields[:, r], -np.inf)
            candidates &= f >= f.max(axis=1, keepdims=True) - tolerance
        return candidates

    def learn(self, before: Placement, after: Placement, actions, valid, a_star) -> None:
        """Every Id of every Shepherd from (s, a, s') of the runs where `valid` (None: all)."""
        if self.ring is not None:
            learn_n(self.ring, self.shepherds, self._fused, before, after, actions, valid)
            return
        fused = self.fused
        if fused is not None:
            runs = None if valid is None else np.flatnonzero(valid)
            fused.learn(before, after, actions, runs, a_star)
            return
        for shepherd in self.shepherds:
            shepherd.learn_at(before, actions, after, valid, a_star)
