"""The field: gathered Q-values summed left to right in float64; grid placement; the
lexicographic filter and the tilings' mean fields."""

from __future__ import annotations

import numpy as np

from shepherd.agents.fast.jit import jit


@jit
def add_field(out, q, rows, cols, weights, priority):
    """out[e, a] += sum over c, left to right, of (weights[e, c] * priority) *
    q[e, rows[e], a, cols[e, c]]: one Shepherd's share of the (E, A) float64 field."""
    for e in range(out.shape[0]):
        for c in range(cols.shape[1]):
            w = weights[e, c] * priority
            for a in range(out.shape[1]):
                out[e, a] += w * np.float64(q[e, rows[e], a, cols[e, c]])


def empty_field(num_runs: int, num_actions: int) -> np.ndarray:
    """(E, A) the start of a sum: -0.0, the float whose sum with any x is x bit for bit
    (with 0.0, a field of -0.0 terms would come out +0.0)."""
    return np.full((num_runs, num_actions), -0.0)


@jit
def _bin(value, low, scale, top):
    """A coordinate's bin on a uniform axis: Grid.bin_indices' arithmetic, as a float."""
    return min(max(np.floor((value - low) * scale), 0.0), top)


@jit
def grid_cells(points, lows, scales, bins, out):
    """out[r, m] = the cell of points[m] (M, D) on grid r, by `shepherd.agents.grid.Grid.cells`'
    arithmetic: per axis floor((p - low) * scale) clipped to 0..N - 1, row-major.
    lows, scales: (R, D) (boxes may differ: offset tilings); bins: (R,) floats; out: (R, M)."""
    for r in range(out.shape[0]):
        top = bins[r] - 1.0
        for m in range(points.shape[0]):
            index = 0.0
            for d in range(points.shape[1]):
                index = index * bins[r] + _bin(
                    np.float64(points[m, d]), lows[r, d], scales[r, d], top
                )
            out[r, m] = np.intp(index)


@jit
def add_fields(out, qs, rows, cols, weights, priorities):
    """out (E, A) += every Shepherd's share, r = 0 first: `add_field` for each. qs may be
    longer than the R of rows (`shepherd.agents.fast.fused.padded_tables`)."""
    for r in range(rows.shape[0]):
        add_field(out, qs[r], rows[r], cols[r], weights[r], priorities[r])


@jit
def stack_fields(out, qs, rows, cols, weights):
    """out (E, R, A), -0.0 on entry: out[:, r] = Shepherd r's own field (`add_field`);
    qs may be padded, as in `add_fields`."""
    runs, actions = out.shape[0], out.shape[2]
    own = np.empty((runs, actions))
    for r in range(out.shape[1]):
        # summed in a contiguous copy of out[:, r]: add_field on the strided out[:, r]
        # itself is one more compiled signature ('A' layout) for the same arithmetic.
        # Copied by loops: a slice assignment compiles numba's broadcast-error message
        # formatting (~2 s in a fresh cache)
        for e in range(runs):
            for a in range(actions):
                own[e, a] = out[e, r, a]
        add_field(own, qs[r], rows[r], cols[r], weights[r], 1.0)
        for e in range(runs):
            for a in range(actions):
                out[e, r, a] = own[e, a]


@jit
def lexicographic(fields, order, tolerance, candidates):
    """candidates (E, A), all True on entry: for Shepherd r in `order` in turn, keep the
    candidates whose fields[e, r] is within `tolerance` of the best candidate's: the
    numpy path's `max(where(candidates, f, -inf)) - tolerance` and `>=`, per run."""
    for e in range(fields.shape[0]):
        for r in order:
            best = -np.inf
            for a in range(fields.shape[2]):
                if candidates[e, a] and fields[e, r, a] > best:
                    best = fields[e, r, a]
            threshold = best - tolerance
            for a in range(fields.shape[2]):
                candidates[e, a] = candidates[e, a] and fields[e, r, a] >= threshold


@jit
def mean_groups(fields, starts, out):
    """out[e, r] = the mean of fields[e, starts[r]:starts[r + 1]] (E, R', A) over its
    rows, added in order, then / their number (`shepherd.agents.execution.mean_fields`:
    a tiled member's field, the mean of its tilings'). starts: (R + 1,); out: (E, R, A)."""
    for e in range(out.shape[0]):
        for r in range(out.shape[1]):
            size = starts[r + 1] - starts[r]
            for a in range(out.shape[2]):
                total = fields[e, starts[r], a]
                for t in range(starts[r] + 1, starts[r + 1]):
                    total += fields[e, t, a]
                out[e, r, a] = total / size
