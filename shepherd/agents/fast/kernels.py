"""Compiled loops for the Ids' hot paths, equal bit for bit to the numpy reference.

A step of a Multi-Shepherd is a few thousand multiply-adds, but in numpy it takes about
60 calls of ~2 us each: too slow for a 10 kHz control loop, whatever the arithmetic.
These kernels (numba, the `fast` extra) place the points on the grids, gather and sum
the field, and run the TD updates, each in one call (`shepherd.agents.fast.fused` strings
them into a step). They run the same float operations in the same order as the numpy code
in `shepherd.agents`' grid, ids, shared_ids and shepherd modules:
- the TD update in Q's dtype: y = gamma * boot (1 for the Id at its goal), then
  q += (y - q) * alpha, every bootstrap read before any write of the run;
- the field in float64, a left-to-right sum over the creeps of (w_c * priority) * Q_c,
  the order in which numpy's `sum(axis=1)` adds (not a BLAS product, whose order is
  the library's own).
So a run's actions and Parquet log do not depend on whether numba is installed; the
tests check both paths against each other. Without fastmath, LLVM neither reorders
nor fuses these operations.

Which path runs is decided in one place, `shepherd.agents.backend`. The kernels live by
job: `bootstrap` (the target over actions), `updates` (one Shepherd's one-step and n-step
TD updates), `field` (the field, grid placement, lexicographic filter, tilings' means),
`stack` (a fused stack's placement, updates and n-step ring); this module names them all.
"""

from shepherd.agents.fast.field import (
    add_field,
    add_fields,
    empty_field,
    grid_cells,
    lexicographic,
    mean_groups,
    stack_fields,
)
from shepherd.agents.fast.jit import TARGET_CODES, numba
from shepherd.agents.fast.stack import (
    F_AXES,
    F_BINS,
    F_GREEN,
    F_RED,
    F_VBINS,
    I_CENTRE,
    I_EDGES,
    I_EDGES_END,
    I_RED_SCALE,
    I_SHARED,
    I_STARTS,
    I_STARTS_END,
    I_TABLE,
    I_VCELLS,
    I_VKIND,
    I_WIDTH,
    NUM_IPARAMS,
    VKIND_EDGES,
    VKIND_NONE,
    VKIND_UNIFORM,
    nstep_stack,
    place_stack,
    td_updates,
)
from shepherd.agents.fast.updates import td_update, td_update_n

__all__ = [
    "F_AXES",
    "F_BINS",
    "F_GREEN",
    "F_RED",
    "F_VBINS",
    "I_CENTRE",
    "I_EDGES",
    "I_EDGES_END",
    "I_RED_SCALE",
    "I_SHARED",
    "I_STARTS",
    "I_STARTS_END",
    "I_TABLE",
    "I_VCELLS",
    "I_VKIND",
    "I_WIDTH",
    "NUM_IPARAMS",
    "TARGET_CODES",
    "VKIND_EDGES",
    "VKIND_NONE",
    "VKIND_UNIFORM",
    "add_field",
    "add_fields",
    "empty_field",
    "grid_cells",
    "lexicographic",
    "mean_groups",
    "nstep_stack",
    "numba",
    "place_stack",
    "stack_fields",
    "td_update",
    "td_update_n",
    "td_updates",
]
