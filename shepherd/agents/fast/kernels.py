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

Which path runs: `SHEPHERD_KERNELS=numpy|numba` in the environment, else numba when it
imports; a Shepherd can also be given `kernels=` directly.
"""

from __future__ import annotations

import os

import numpy as np

try:
    import numba
except ImportError:  # the `fast` extra is not installed: the numpy reference runs
    numba = None

KERNELS = ("numpy", "numba")
TARGET_CODES = {"max": 0, "mean": 1, "combined": 2}


def check_kernels(kernels: str | None) -> str:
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


def _jit(function):
    """Compiled once and cached on disk next to this module (or in numba's user cache);
    where neither is writable, numba refuses to cache, and each process compiles anew."""
    if numba is None:
        return function
    try:
        return numba.njit(cache=True, nogil=True, error_model="numpy")(function)
    except RuntimeError:  # "cannot cache function ...: no locator available"
        return numba.njit(nogil=True, error_model="numpy")(function)


@_jit
def _bootstrap(block, starts, width, base, target, a_star, out, spare):
    """out[j W + i] = the bootstrap over actions of block[:, starts[j] + base + i] (see
    `shepherd.agents.ids.bootstrap`), in numpy's order: from action 0 up. block: (A, O);
    spare: scratch of out's size."""
    if block.shape[0] == 5 and target != 2:  # WaterWorld's five actions: one pass
        _bootstrap5(block, starts, width, base, target == 1, out)
        return
    if len(starts) == 1:  # one long window (dense Ids): slices, so the loops vectorize
        _bootstrap_window(block, starts[0] + base, target, a_star, out, spare)
        return
    first = block[a_star if target == 2 else 0]
    for j in range(len(starts)):  # loops, not slice assignment: numba's is generic, slow
        at, to = starts[j] + base, j * width
        for i in range(width):
            out[to + i] = first[at + i]
    if target == 2:
        return
    for a in range(1, block.shape[0]):
        values = block[a]
        if target != 1:  # see _bootstrap_window for the copy
            for k in range(len(out)):
                spare[k] = out[k]
        for j in range(len(starts)):
            at, to = starts[j] + base, j * width
            if target == 1:
                for i in range(width):
                    out[to + i] += values[at + i]
            else:
                for i in range(width):
                    value, best = values[at + i], spare[to + i]
                    out[to + i] = value if value > best else best
    if target == 1:
        _divide(out, block.shape[0])


@_jit
def _bootstrap5(block, starts, width, base, mean, out):
    """`_bootstrap` of a five-action block, target max or mean: each column's five values
    in one expression, action 0 first, as the general loop folds them (max keeps the
    running value unless the next is greater; the mean adds in the dtype, then divides), so
    the bits are the same; over slices, which LLVM vectorizes (about 5x the general loop)."""
    b0, b1, b2, b3, b4 = block[0], block[1], block[2], block[3], block[4]
    five = np.float32(5.0)
    for j in range(len(starts)):
        at, to = starts[j] + base, j * width
        s0, s1, s2 = b0[at : at + width], b1[at : at + width], b2[at : at + width]
        s3, s4, o = b3[at : at + width], b4[at : at + width], out[to : to + width]
        if mean:
            for i in range(width):
                o[i] = ((((s0[i] + s1[i]) + s2[i]) + s3[i]) + s4[i]) / five
        else:
            for i in range(width):
                o[i] = max(max(max(max(s0[i], s1[i]), s2[i]), s3[i]), s4[i])


@_jit
def _bootstrap_window(block, at, target, a_star, out, spare):
    """_bootstrap of one window of len(out) columns from `at`."""
    width = len(out)
    first = block[a_star if target == 2 else 0][at : at + width]
    for i in range(width):
        out[i] = first[i]
    if target == 2:
        return
    for a in range(1, block.shape[0]):
        values = block[a][at : at + width]
        if target == 1:
            for i in range(width):
                out[i] += values[i]
            continue
        # the running max goes through a copy: a select written back to its own source
        # compiles to masked stores, several times slower than a blend on some CPUs
        for i in range(width):
            spare[i] = out[i]
        for i in range(width):
            value, best = values[i], spare[i]
            out[i] = value if value > best else best
    if target == 1:
        _divide(out, block.shape[0])


@_jit
def _divide(out, count):
    """numpy's mean divides the float32 sum in float64 and rounds to float32: that is the
    float32 quotient (a double rounding that is exact for division)."""
    divisor = np.float32(count)
    for k in range(len(out)):
        out[k] = out[k] / divisor


@_jit
def td_update(
    q,
    runs,
    rows_tm1,
    a_tm1,
    rows_t,
    cells_tm1,
    cells_t,
    starts,
    width,
    padded,
    centre,
    alpha,
    gamma,
    target,
    a_star,
):
    """The TD update of every Id of every listed run b, in place.

    Id k = j W + i of run e = runs[b], seen from a cell c, sits in column starts[j] +
    centre - padded[c] + i of the table q[e, row, action]. Its value at (rows_tm1[b],
    a_tm1[b]) from cells_tm1[b] moves by alpha towards y_k = 1 if k == cells_t[b] (its
    goal is reached) else gamma * boot(q[e, rows_t[b], :, its column from cells_t[b]]);
    all of a run's y are read before its writes.

    Dense Ids (`shepherd.agents.ids`): rows are states, one run of W = K columns from 0,
    padded all 0 and centre 0. Shared Ids (`shepherd.agents.shared_ids`): rows are velocity
    contexts, starts the padded index of each grid row's first cell (W = N cells each),
    padded and centre the OffsetIndex's. target: a TARGET_CODES value; a_star: (B,)
    actions for target "combined".
    """
    y = np.empty(len(starts) * width, q.dtype)
    spare = np.empty(len(y), q.dtype)
    for b in range(len(runs)):
        e, goal = runs[b], cells_t[b]
        _bootstrap(
            q[e, rows_t[b]], starts, width, centre - padded[goal], target, a_star[b], y, spare
        )
        for k in range(len(y)):
            y[k] = gamma * y[k]
        y[goal] = 1.0
        _move_towards(
            q[e, rows_tm1[b], a_tm1[b]], centre - padded[cells_tm1[b]], starts, width, y, alpha
        )


@_jit
def _move_towards(row, base, starts, width, y, alpha):
    """row's goals' values += (y - value) * alpha: goal j W + i sits at column starts[j] +
    base + i of the table row (A's one action), y (J W,) in goal order."""
    for j in range(len(starts)):
        at = starts[j] + base
        old, new = row[at : at + width], y[j * width : (j + 1) * width]
        for i in range(width):
            old[i] += (new[i] - old[i]) * alpha


@_jit
def _horizon_target(
    q, e, rows_after, reached, h, starts, width, padded, centre, powers, target, y, spare
):
    """y = the h-step target of every goal (`td_update_n`): powers[h] * boot at
    rows_after[h - 1], then powers[i] for the goals reached at i = h - 1 down to 0."""
    goal = reached[h - 1]
    _bootstrap(q[e, rows_after[h - 1]], starts, width, centre - padded[goal], target, 0, y, spare)
    g = powers[h]
    for k in range(len(y)):
        y[k] = g * y[k]
    for i in range(h - 1, -1, -1):
        y[reached[i]] = powers[i]


@_jit
def _nstep_one(
    q, e, row_tm1, a_tm1, cell_tm1, rows_after, reached, starts, width, padded, centre,
    alpha, powers, target, best, y, spare, other,
):  # fmt: skip
    """One transition's m-step update (m = len(reached)): y the m-step target, or with
    `best` the elementwise max of the h-step targets, h = m first, then 1..m - 1."""
    m = len(reached)
    _horizon_target(
        q, e, rows_after, reached, m, starts, width, padded, centre, powers, target, y, spare
    )
    if best:
        for h in range(1, m):
            _horizon_target(
                q, e, rows_after, reached, h, starts, width, padded, centre, powers, target,
                other, spare,
            )  # fmt: skip
            for k in range(len(y)):  # keeps y[k] unless other[k] is greater, as `>` did
                y[k] = max(y[k], other[k])
    _move_towards(q[e, row_tm1, a_tm1], centre - padded[cell_tm1], starts, width, y, alpha)


@_jit
def td_update_n(
    q,
    runs,
    rows_tm1,
    a_tm1,
    rows_after,
    cells_tm1,
    reached,
    starts,
    width,
    padded,
    centre,
    alpha,
    powers,
    target,
    best,
):
    """`td_update` with an m-step target (`shepherd.agents.nstep`): rows_after and
    reached (m, B) the rows and cells of s_{t+1..t+m}; powers (>= m + 1,) gamma^i in q's
    dtype. y_k = powers[m] * boot at s_{t+m}, then from i = m - 1 down to 0,
    y[reached[i, b]] = powers[i] (the first reach wins); with `best`, the max of that
    over the horizons 1..m. m = 1 with powers [1, gamma] is `td_update`'s arithmetic."""
    y = np.empty(len(starts) * width, q.dtype)
    spare, other = np.empty(len(y), q.dtype), np.empty(len(y), q.dtype)
    for b in range(len(runs)):
        _nstep_one(
            q, runs[b], rows_tm1[b], a_tm1[b], cells_tm1[b], rows_after[:, b], reached[:, b],
            starts, width, padded, centre, alpha, powers, target, best, y, spare, other,
        )  # fmt: skip


@_jit
def add_field(out, q, rows, cols, weights, priority):
    """out[e, a] += sum over c, left to right, of (weights[e, c] * priority) *
    q[e, rows[e], a, cols[e, c]]: one Shepherd's share of the (E, A) float64 field."""
    for e in range(out.shape[0]):
        for c in range(cols.shape[1]):
            w = weights[e, c] * priority
            for a in range(out.shape[1]):
                out[e, a] += w * np.float64(q[e, rows[e], a, cols[e, c]])


_EMPTY_FIELDS: dict[tuple[int, int], np.ndarray] = {}


def empty_field(num_runs: int, num_actions: int) -> np.ndarray:
    """(E, A) the start of a sum: -0.0, the float whose sum with any x is x bit for bit
    (with 0.0, a field of -0.0 terms would come out +0.0)."""
    key = (num_runs, num_actions)
    if key not in _EMPTY_FIELDS:
        _EMPTY_FIELDS[key] = np.full(key, -0.0)
    return _EMPTY_FIELDS[key].copy()


@_jit
def _bin(value, low, scale, top):
    """A coordinate's bin on a uniform axis: Grid.bin_indices' arithmetic, as a float."""
    return min(max(np.floor((value - low) * scale), 0.0), top)


@_jit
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


# Fused kernels for a stack of R Shepherds (`shepherd.agents.fast.fused`). Their
# parameters come packed per Shepherd (FUSED_* below name the columns), so that a step
# is three calls whatever R is: numba's dispatch costs ~0.15 us an argument.
F_BINS, F_VBINS, F_GREEN, F_RED, F_AXES = 0, 1, 2, 3, 4  # then scale, vlow, vscale x D
I_VKIND, I_VCELLS, I_SHARED, I_CENTRE, I_EDGES, I_EDGES_END, I_TABLE = range(7)
I_WIDTH, I_STARTS, I_STARTS_END, I_RED_SCALE = 7, 8, 9, 10
NUM_IPARAMS = 11
VKIND_NONE, VKIND_UNIFORM, VKIND_EDGES = 0, 1, 2


@_jit
def place_stack(
    point,
    velocity,
    goals,
    good,
    lows,
    fparams,
    iparams,
    edges,
    contexts,
    padded,
    rows,
    cells,
    cols,
    weights,
):
    """Every Shepherd's view of a batch of `WorldView`s (`shepherd.env.view`), in one pass.

    For Shepherd r and run e: cells[r, e] the player's cell; rows[r, e] the table row of
    the state (dense: cell x V + velocity cell; shared: velocity cell + wall context);
    cols[r, e, c] creep c's column at that row (dense: its cell; shared: its offset);
    weights[r, e, c] green or red by its colour (red times the run's share of green
    creeps where iparams[r, I_RED_SCALE] is set). The arithmetic is `Grid.cells`',
    `EdgeGrid.cells`' and `Shepherd.field_index`'s, so each equals the numpy path's.
    point, velocity: (E, D) the player's; goals: (E, C, D) the creeps' centres; good:
    (E, C) bool, green; lows: (R, D) each grid's low corner (offset tilings move it); the
    rest packed as above.
    """
    dims = lows.shape[1]
    for r in range(rows.shape[0]):
        bins, vbins = fparams[r, F_BINS], fparams[r, F_VBINS]
        vkind, shared, table = iparams[r, I_VKIND], iparams[r, I_SHARED], iparams[r, I_TABLE]
        for e in range(point.shape[0]):
            vcell = 0
            if vkind == VKIND_UNIFORM:
                index = 0.0
                for d in range(dims):
                    index = index * vbins + _bin(
                        np.float64(velocity[e, d]),
                        fparams[r, F_AXES + dims + d],
                        fparams[r, F_AXES + 2 * dims + d],
                        vbins - 1.0,
                    )
                vcell = np.intp(index)
            elif vkind == VKIND_EDGES:  # searchsorted(edges, v, side="right") per axis
                count = iparams[r, I_EDGES_END] - iparams[r, I_EDGES] + 1
                for d in range(dims):
                    value, b = np.float64(velocity[e, d]), 0
                    while b < count - 1 and edges[iparams[r, I_EDGES] + b] <= value:
                        b += 1
                    vcell = vcell * count + b
            for p in range(cols.shape[2] + 1):
                index = 0.0
                for d in range(dims):
                    x = point[e, d] if p == 0 else goals[e, p - 1, d]
                    index = index * bins + _bin(
                        np.float64(x),
                        lows[r, d],
                        fparams[r, F_AXES + d],
                        bins - 1.0,
                    )
                cell = np.intp(index)
                if p == 0:
                    cells[r, e] = cell
                    if shared:
                        rows[r, e] = vcell + contexts[table + cell]
                    else:
                        rows[r, e] = cell * iparams[r, I_VCELLS] + vcell
                elif shared:
                    cols[r, e, p - 1] = (
                        padded[table + cell] - padded[table + cells[r, e]] + iparams[r, I_CENTRE]
                    )
                else:
                    cols[r, e, p - 1] = cell
            red = fparams[r, F_RED]
            if iparams[r, I_RED_SCALE]:  # red_scale "green_share": x greens / creeps
                greens = 0
                for c in range(cols.shape[2]):
                    greens += good[e, c]
                red = red * (greens / cols.shape[2])
            for c in range(cols.shape[2]):
                weights[r, e, c] = fparams[r, F_GREEN] if good[e, c] else red


@_jit
def add_fields(out, qs, rows, cols, weights, priorities):
    """out (E, A) += every Shepherd's share, r = 0 first: `add_field` for each."""
    for r in range(len(qs)):
        add_field(out, qs[r], rows[r], cols[r], weights[r], priorities[r])


@_jit
def stack_fields(out, qs, rows, cols, weights):
    """out (E, R, A), -0.0 on entry: out[:, r] = Shepherd r's own field (`add_field`)."""
    for r in range(len(qs)):
        add_field(out[:, r], qs[r], rows[r], cols[r], weights[r], 1.0)


@_jit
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


@_jit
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


@_jit
def td_updates(
    qs,
    runs,
    actions,
    a_star,
    rows_tm1,
    cells_tm1,
    rows_t,
    cells_t,
    iparams,
    starts,
    padded,
    alphas,
    gammas,
    targets,
):
    """`td_update` for every Shepherd r of a stack, on the listed runs: rows_* and
    cells_* are (R, E) (`place_stack`), actions and a_star (E,); starts and padded
    packed as `shepherd.agents.fast.fused` describes (dense Ids: one start 0, padded all 0)."""
    for r in range(len(qs)):
        table = iparams[r, I_TABLE]
        n = len(padded) if r == len(qs) - 1 else iparams[r + 1, I_TABLE]
        _td_stack_one(
            qs[r],
            runs,
            actions,
            a_star,
            rows_tm1[r],
            cells_tm1[r],
            rows_t[r],
            cells_t[r],
            starts[iparams[r, I_STARTS] : iparams[r, I_STARTS_END]],
            iparams[r, I_WIDTH],
            padded[table:n],
            iparams[r, I_CENTRE],
            alphas[r],
            gammas[r],
            targets[r],
        )


@_jit
def _td_stack_one(
    q,
    runs,
    actions,
    a_star,
    rows_tm1,
    cells_tm1,
    rows_t,
    cells_t,
    starts,
    width,
    padded,
    centre,
    alpha,
    gamma,
    target,
):
    """One Shepherd's `td_update` with (E,) per-run arrays indexed by run, not by b."""
    td_update(
        q,
        runs,
        rows_tm1[runs],
        actions[runs],
        rows_t[runs],
        cells_tm1[runs],
        cells_t[runs],
        starts,
        width,
        padded,
        centre,
        alpha,
        gamma,
        target,
        a_star[runs],
    )


@_jit
def _window_update(
    q, e, rows, cells, actions, r, start, m, starts, width, padded, centre, alpha, powers,
    target, best, y, spare, other, rows_after, reached,
):  # fmt: skip
    """`td_update_n` of one window of an `NStepRing` (`shepherd.agents.nstep`): run e's
    transition at ring slot `start`, horizon m, table r of the ring's (S, R, E) rows and
    cells and (S, E) actions; y, spare, other: scratch of the table's K goals;
    rows_after, reached: (n,) scratch."""
    slots = rows.shape[0]
    for i in range(m):
        at = (start + 1 + i) % slots
        rows_after[i], reached[i] = rows[at, r, e], cells[at, r, e]
    _nstep_one(
        q, e, rows[start, r, e], actions[start, e], cells[start, r, e], rows_after[:m],
        reached[:m], starts, width, padded, centre, alpha, powers, target, best, y, spare,
        other,
    )  # fmt: skip


@_jit
def nstep_stack(
    qs,
    rows,
    cells,
    actions,
    open_,
    t,
    valid,
    rows_tm1,
    cells_tm1,
    acts,
    rows_t,
    cells_t,
    iparams,
    starts,
    padded,
    alphas,
    powers,
    targets,
    best,
):
    """`NStepRing.push` and the updates of the windows it makes due, for every Shepherd of
    a stack, in one call: the ring (rows, cells (S, R, E), actions (S, E), open_ (E,))
    is updated in place; t the steps pushed before; valid (E,) bool; rows_*, cells_* (R, E)
    of s and s' (`place_stack`), acts (E,); best: the max over horizons. A run's windows
    go oldest first, as `push` lists them (runs and Shepherds have tables of their own:
    their order is free)."""
    slots = rows.shape[0]
    n = slots - 1
    here, nxt = t % slots, (t + 1) % slots
    for r in range(rows.shape[1]):
        for e in range(rows.shape[2]):
            rows[here, r, e], cells[here, r, e] = rows_tm1[r, e], cells_tm1[r, e]
            rows[nxt, r, e], cells[nxt, r, e] = rows_t[r, e], cells_t[r, e]
    for e in range(rows.shape[2]):
        actions[here, e] = acts[e]
    rows_after, reached = np.empty(n, np.intp), np.empty(n, np.intp)
    most = 0  # one scratch for all tables, cut to each one's goals
    for r in range(len(qs)):
        goals = (iparams[r, I_STARTS_END] - iparams[r, I_STARTS]) * iparams[r, I_WIDTH]
        most = max(most, goals)
    scratch = np.empty((3, most), qs[0].dtype)
    for r in range(len(qs)):
        table = iparams[r, I_TABLE]
        end = len(padded) if r == len(qs) - 1 else iparams[r + 1, I_TABLE]
        own_starts = starts[iparams[r, I_STARTS] : iparams[r, I_STARTS_END]]
        width, centre = iparams[r, I_WIDTH], iparams[r, I_CENTRE]
        goals = len(own_starts) * width
        y, spare, other = scratch[0, :goals], scratch[1, :goals], scratch[2, :goals]
        for e in range(rows.shape[2]):
            if not valid[e]:  # a re-deal: the open windows end at s
                for age in range(n - 1, 0, -1):
                    if open_[e] >= age:
                        _window_update(
                            qs[r], e, rows, cells, actions, r, (here - age + slots) % slots,
                            age, own_starts, width, padded[table:end], centre, alphas[r],
                            powers[r], targets[r], best, y, spare, other, rows_after, reached,
                        )  # fmt: skip
            elif open_[e] + 1 == n:
                _window_update(
                    qs[r], e, rows, cells, actions, r, (nxt - n + slots) % slots, n,
                    own_starts, width, padded[table:end], centre, alphas[r], powers[r],
                    targets[r], best, y, spare, other, rows_after, reached,
                )  # fmt: skip
    for e in range(rows.shape[2]):
        if not valid[e]:
            open_[e] = 0
        elif open_[e] + 1 == n:
            open_[e] = n - 1
        else:
            open_[e] += 1
