"""One Shepherd's TD updates, one-step and n-step, compiled (`shepherd.agents.ids`' and
`shepherd.agents.shared_ids`' arithmetic, bit for bit)."""

from __future__ import annotations

import numpy as np

from shepherd.agents.fast.bootstrap import _bootstrap
from shepherd.agents.fast.jit import jit


@jit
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


@jit
def _move_towards(row, base, starts, width, y, alpha):
    """row's goals' values += (y - value) * alpha: goal j W + i sits at column starts[j] +
    base + i of the table row (A's one action), y (J W,) in goal order."""
    for j in range(len(starts)):
        at = starts[j] + base
        old, new = row[at : at + width], y[j * width : (j + 1) * width]
        for i in range(width):
            old[i] += (new[i] - old[i]) * alpha


@jit
def _horizon_target(
    q, e, rows_after, reached, h, starts, width, padded, centre, powers, target, y, spare
):
    """y = the h-step target of every goal (`td_update_n`): powers[h] * boot at
    rows_after[h - 1], then powers[i] for the goals reached at i = h - 1 down to 0."""
    goal = reached[h - 1]
    # a_star as a typed int: a literal 0 would compile _bootstrap once more (Literal[int])
    no_action = np.intp(0)
    base = centre - padded[goal]
    _bootstrap(q[e, rows_after[h - 1]], starts, width, base, target, no_action, y, spare)
    g = powers[h]
    for k in range(len(y)):
        y[k] = g * y[k]
    for i in range(h - 1, -1, -1):
        y[reached[i]] = powers[i]


@jit
def _nstep_one(
    q,
    e,
    row_tm1,
    a_tm1,
    cell_tm1,
    rows_after,
    reached,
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
):
    """One transition's m-step update (m = len(reached)): y the m-step target, or with
    `best` the elementwise max of the h-step targets, h = m first, then 1..m - 1."""
    m = len(reached)
    _horizon_target(
        q, e, rows_after, reached, m, starts, width, padded, centre, powers, target, y, spare
    )
    if best:
        for h in range(1, m):
            _horizon_target(
                q,
                e,
                rows_after,
                reached,
                h,
                starts,
                width,
                padded,
                centre,
                powers,
                target,
                other,
                spare,
            )
            for k in range(len(y)):  # keeps y[k] unless other[k] is greater, as `>` did
                y[k] = max(y[k], other[k])
    _move_towards(q[e, row_tm1, a_tm1], centre - padded[cell_tm1], starts, width, y, alpha)


@jit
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
            q,
            runs[b],
            rows_tm1[b],
            a_tm1[b],
            cells_tm1[b],
            rows_after[:, b],
            reached[:, b],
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
