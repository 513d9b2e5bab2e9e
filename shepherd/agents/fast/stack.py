"""Fused kernels for a stack of R Shepherds (`shepherd.agents.fast.fused`): placing,
the one-step updates and the n-step ring of every Shepherd, each in one call."""

from __future__ import annotations

import numpy as np

from shepherd.agents.fast.field import _bin
from shepherd.agents.fast.jit import jit
from shepherd.agents.fast.updates import _nstep_one, td_update

# parameters come packed per Shepherd (FUSED_* below name the columns), so that a step
# is three calls whatever R is: numba's dispatch costs ~0.15 us an argument.
F_BINS, F_VBINS, F_GREEN, F_RED, F_AXES = 0, 1, 2, 3, 4  # then scale, vlow, vscale x D
I_VKIND, I_VCELLS, I_SHARED, I_CENTRE, I_EDGES, I_EDGES_END, I_TABLE = range(7)
I_WIDTH, I_STARTS, I_STARTS_END, I_RED_SCALE = 7, 8, 9, 10
NUM_IPARAMS = 11
VKIND_NONE, VKIND_UNIFORM, VKIND_EDGES = 0, 1, 2


@jit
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


@jit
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
    packed as `shepherd.agents.fast.fused` describes (dense Ids: one start 0, padded all 0).
    qs may be longer than R (`shepherd.agents.fast.fused.padded_tables`): iparams' rows
    count the Shepherds."""
    stack = iparams.shape[0]
    for r in range(stack):
        table = iparams[r, I_TABLE]
        n = len(padded) if r == stack - 1 else iparams[r + 1, I_TABLE]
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


@jit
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


@jit
def _window_update(
    q,
    e,
    rows,
    cells,
    actions,
    r,
    start,
    m,
    starts,
    width,
    padded,
    centre,
    alpha,
    powers,
    target,
    best,
    y,
    spare,
    other,
    rows_after,
    reached,
):
    """`td_update_n` of one window of an `NStepRing` (`shepherd.agents.nstep`): run e's
    transition at ring slot `start`, horizon m, table r of the ring's (S, R, E) rows and
    cells and (S, E) actions; y, spare, other: scratch of the table's K goals;
    rows_after, reached: (n,) scratch."""
    slots = rows.shape[0]
    for i in range(m):
        at = (start + 1 + i) % slots
        rows_after[i], reached[i] = rows[at, r, e], cells[at, r, e]
    _nstep_one(
        q,
        e,
        rows[start, r, e],
        actions[start, e],
        cells[start, r, e],
        rows_after[:m],
        reached[:m],
        starts,
        width,
        padded,
        centre,
        alpha,
        powers,
        target,
        best,
        y,
        spare,
        other,
    )


@jit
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
    their order is free). qs may be padded, as in `td_updates`."""
    slots, stack = rows.shape[0], iparams.shape[0]
    n = slots - 1
    here, nxt = t % slots, (t + 1) % slots
    _ring_record(rows, cells, actions, here, nxt, rows_tm1, cells_tm1, acts, rows_t, cells_t)
    rows_after, reached = np.empty(n, np.intp), np.empty(n, np.intp)
    most = 0  # one scratch for all tables, cut to each one's goals
    for r in range(stack):
        goals = (iparams[r, I_STARTS_END] - iparams[r, I_STARTS]) * iparams[r, I_WIDTH]
        most = max(most, goals)
    scratch = np.empty((3, most), qs[0].dtype)
    for r in range(stack):
        table = iparams[r, I_TABLE]
        end = len(padded) if r == stack - 1 else iparams[r + 1, I_TABLE]
        own_starts = starts[iparams[r, I_STARTS] : iparams[r, I_STARTS_END]]
        width, centre = iparams[r, I_WIDTH], iparams[r, I_CENTRE]
        goals = len(own_starts) * width
        y, spare, other = scratch[0, :goals], scratch[1, :goals], scratch[2, :goals]
        for e in range(rows.shape[2]):
            # valid: the window of horizon n, if full; a re-deal: every open window ends
            # at s, the oldest (horizon n - 1) first
            top, low, origin = (n, n, nxt) if valid[e] else (n - 1, 1, here)
            for age in range(top, low - 1, -1):
                if (open_[e] + 1 == n) if valid[e] else (open_[e] >= age):
                    _window_update(
                        qs[r],
                        e,
                        rows,
                        cells,
                        actions,
                        r,
                        (origin - age + slots) % slots,
                        age,
                        own_starts,
                        width,
                        padded[table:end],
                        centre,
                        alphas[r],
                        powers[r],
                        targets[r],
                        best,
                        y,
                        spare,
                        other,
                        rows_after,
                        reached,
                    )
    for e in range(rows.shape[2]):
        if not valid[e]:
            open_[e] = 0
        elif open_[e] + 1 == n:
            open_[e] = n - 1
        else:
            open_[e] += 1


@jit
def _ring_record(rows, cells, actions, here, nxt, rows_tm1, cells_tm1, acts, rows_t, cells_t):
    """The ring's slots `here` and `nxt` = s and s' of every table and run (as
    `NStepRing.push` writes them), and the actions at `here`."""
    for r in range(rows.shape[1]):
        for e in range(rows.shape[2]):
            rows[here, r, e], cells[here, r, e] = rows_tm1[r, e], cells_tm1[r, e]
            rows[nxt, r, e], cells[nxt, r, e] = rows_t[r, e], cells_t[r, e]
    for e in range(rows.shape[2]):
        actions[here, e] = acts[e]
