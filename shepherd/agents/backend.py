"""Which code computes, numpy or numba: the one place that decides, and the one call into
each of the two for everything that has both.

`choose` turns a `kernels` argument into "numpy" or "numba" (None: `SHEPHERD_KERNELS` in
the environment, else numba when it imports); the agents keep that string and hand it
back here with each call, so that no other module tests for numba:
- `td_update`, `td_update_n`: a table's TD update from a bundle of transitions and its
  learning rule (`shepherd.agents.tables`), by the table's numpy reference
  (`Table.reference`) or the compiled kernel (`shepherd.agents.fast.updates`);
- `fused_stack`: the compiled stack of Shepherds that learn and act together, or None;
- `field`, `mean_fields`, `lexicographic`, `grid_cells`: the field of one or several
  Shepherds, the tilings' mean fields, the lexicographic filter, grid placement.
Both give the same bits (`shepherd.agents.fast.kernels` says how): the choice changes the
speed only.
"""

from __future__ import annotations

import math
import os

import numpy as np

from shepherd.agents.fast import kernels as compiled
from shepherd.agents.fast.fused import FusedStack
from shepherd.agents.tables import Rule, Table, Transitions

KERNELS = ("numpy", "numba")
#: numba's module, None without the `fast` extra (then only numpy runs)
numba = compiled.numba


def choose(kernels: str | None) -> str:
    """None -> the process default (`SHEPHERD_KERNELS`, else numba if installed);
    otherwise one of KERNELS, "numba" only when it imports."""
    if kernels is None:
        kernels = os.environ.get("SHEPHERD_KERNELS") or ("numba" if numba else "numpy")
    if kernels not in KERNELS:
        raise ValueError(
            f"kernels must be one of {KERNELS}, got {kernels!r} "
            f"(SHEPHERD_KERNELS or the kernels argument)"
        )
    if kernels == "numba" and numba is None:
        raise ValueError(
            "kernels 'numba' needs numba: pip install 'shepherd-rl[fast]', or use kernels 'numpy'"
        )
    return kernels


def fused_stack(shepherds: list, kernels: str) -> FusedStack | None:
    """The Shepherds' compiled stack, when the stack and every Shepherd are on numba and
    they fit one (`FusedStack.fits`); None: each Shepherd computes on its own."""
    compiled_all = kernels == "numba" and all(s.kernels == "numba" for s in shepherds)
    return FusedStack(shepherds) if compiled_all and FusedStack.fits(shepherds) else None


def _zeros(length: int) -> np.ndarray:
    return np.zeros(length, np.intp)


def td_update(table: Table, batch: Transitions, rule: Rule, kernels: str) -> None:
    """Every Id of `table` from the one-step transitions `batch`, in place."""
    if kernels != "numba":
        table.reference(table.q, batch, rule)
        return
    q, layout = table.q, table.layout()
    runs = np.arange(q.shape[0]) if batch.runs is None else batch.runs
    compiled.td_update(
        q,
        runs,
        batch.rows_tm1,
        batch.actions,
        batch.rows_t,
        _zeros(len(runs)) if batch.cells_tm1 is None else batch.cells_tm1,
        batch.cells_t,
        layout.starts,
        layout.width,
        layout.padded,
        layout.centre,
        q.dtype.type(rule.alpha),
        q.dtype.type(rule.gamma),
        compiled.TARGET_CODES[rule.target],
        _zeros(len(runs)) if batch.a_star is None else batch.a_star,
    )


def td_update_n(table: Table, batch: Transitions, rule: Rule, kernels: str) -> None:
    """Every Id of `table` from the m-step windows `batch` (rows_t, cells_t (m, B)), in place."""
    if kernels != "numba":
        table.reference_n(table.q, batch, rule)
        return
    q, layout = table.q, table.layout()
    runs = np.arange(q.shape[0]) if batch.runs is None else batch.runs
    if len(runs) == 0:
        return
    compiled.td_update_n(
        q,
        runs,
        batch.rows_tm1,
        batch.actions,
        np.asarray(batch.rows_t),
        _zeros(len(runs)) if batch.cells_tm1 is None else batch.cells_tm1,
        np.asarray(batch.cells_t),
        layout.starts,
        layout.width,
        layout.padded,
        layout.centre,
        q.dtype.type(rule.alpha),
        rule.powers,
        compiled.TARGET_CODES[rule.target],
        bool(rule.best),
    )


def weighted_sum(w: np.ndarray, q_s: np.ndarray) -> np.ndarray:
    """w (E, C) and q_s (E, C, A) -> (E, A) float64 sum over c of w_c q_c, added left to
    right (numpy adds a non-innermost axis in order; a BLAS matmul would not say in which
    order): the sum `shepherd.agents.fast.kernels.add_field` computes, bit for bit."""
    return (w[:, :, None] * q_s).sum(axis=1)


def field(shepherds: list, priorities, placement, kernels: str, priority_row=None) -> np.ndarray:
    """(E, A) the sum over the Shepherds of priority x field: one sum over every Shepherd's
    creeps in turn, of weight x priority x Q. priorities: (R,) float64, or None for one
    Shepherd's own field; priority_row: C -> (R C,) each priority repeated over the C
    creeps (the numpy path's, which its caller may keep)."""
    first = shepherds[0]
    if kernels == "numba":
        out = compiled.empty_field(first.num_runs, first.rules.num_actions)
        for shepherd, priority in zip(
            shepherds, [1.0] if priorities is None else priorities.tolist()
        ):
            w, rows, cols = shepherd.field_index(placement)
            compiled.add_field(out, shepherd.q, rows, cols, w, priority)
        return out
    if priorities is None:
        return weighted_sum(*first.field_terms(placement))
    terms = [s.field_terms(placement) for s in shepherds]
    w = np.concatenate([t[0] for t in terms], axis=1)  # the creeps side by side
    num_creeps = terms[0][0].shape[1]
    w *= np.repeat(priorities, num_creeps) if priority_row is None else priority_row(num_creeps)
    return weighted_sum(w, np.concatenate([t[1] for t in terms], axis=1))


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


def lexicographic(fields: np.ndarray, order, tolerance: float, kernels: str) -> np.ndarray:
    """(E, A) bool: the actions left after each Shepherd r in `order` keeps those within
    `tolerance` of its best, of fields (E, R, A)."""
    candidates = np.ones(fields[:, 0].shape, bool)
    if kernels == "numba":
        compiled.lexicographic(fields, order, float(tolerance), candidates)
        return candidates
    for r in order:
        f = np.where(candidates, fields[:, r], -np.inf)
        candidates &= f >= f.max(axis=1, keepdims=True) - tolerance
    return candidates


def grid_cells(stack, points: np.ndarray, kernels: str) -> list[np.ndarray]:
    """(..., D) points -> one (...) intp array of cells per grid of a
    `shepherd.agents.grid.GridStack` (its numpy `reference_cells`, or one compiled pass)."""
    if kernels != "numba":
        return stack.reference_cells(points)
    lead = points.shape[:-1]
    out = np.empty((len(stack.grids), math.prod(lead)), np.intp)
    compiled.grid_cells(
        points.reshape(-1, stack.dims), stack.flat_lows, stack.flat_scales, stack.flat_bins, out
    )
    return list(out.reshape((len(stack.grids),) + lead))
