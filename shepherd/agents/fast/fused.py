"""A stack of Shepherds acting and learning in three compiled calls per step (numba).

In numpy a Multi-Shepherd(3, 7, 23) step is some 60 small calls, each Shepherd placing,
gathering and updating on its own; at one run that is ~100 us of call overhead for a few
thousand multiply-adds. `FusedStack` packs what the Shepherds need (grids,
velocity bins, tables, weights) into a few arrays once, so that a step is:
`place_stack` (every Shepherd's state row, cell and creep columns, once per observation),
`add_fields` (the prioritized field) and `td_updates` (every Id of every Shepherd).
The arithmetic is the numpy path's (`shepherd.agents.fast.kernels` says how), and the tests check
the two paths give the same actions and the same tables.

Packed per Shepherd r (`shepherd.agents.fast.kernels` names the columns): fparams (R, 4 + 3D)
floats [bins, velocity bins, green, red, scale (D), velocity low (D), velocity scale
(D)]; iparams (R, 11) ints [velocity kind, velocity cells, shared, centre, edges from,
edges to, table from, width, starts from, starts to, red scale]. Tables (wall contexts, padded
offset indices; zeros for dense Ids) lie end to end in `contexts` and `padded`, one
segment of K_r per Shepherd from `table from`.
"""

from __future__ import annotations

import operator

import numpy as np

from shepherd.agents.fast import kernels as compiled

#: the tables go to the kernels as a tuple padded to a multiple of this many: numba types
#: a tuple by its length, so without padding every stack size (1, 2, 3, 6 Shepherds ...)
#: compiles each kernel anew (~1-3 s a signature); a padding table costs ~0.2 us a call
TUPLE_QUANTUM = 4
_FILLERS: dict = {}  # one (1, 1, 1, 1) padding table per dtype


def padded_tables(qs: tuple[np.ndarray, ...]) -> tuple[np.ndarray, ...]:
    """qs, then filler tables of the same dtype and rank up to a multiple of
    `TUPLE_QUANTUM`. The kernels count Shepherds by their packed parameters' rows, so
    they never read a filler."""
    missing = -len(qs) % TUPLE_QUANTUM
    if not missing:
        return qs
    dtype = qs[0].dtype
    if dtype not in _FILLERS:
        _FILLERS[dtype] = np.zeros((1,) * qs[0].ndim, dtype)
    return qs + (_FILLERS[dtype],) * missing


def _without_gamma(settings: list[tuple]) -> list[tuple]:
    """`_SETTINGS` tuples without gamma (their second item)."""
    return [t[:1] + t[2:] for t in settings]


#: a Shepherd's settings that the packed parameters are made from (the table's own q:
#: `Shepherd.q` is a property)
_SETTINGS = operator.attrgetter(
    "alpha",
    "gamma",
    "target",
    "green_weight",
    "red_weight",
    "red_scale",
    "table.q.shape",
    "table.q.dtype",
)


class FusedStack:
    """The compiled step of Shepherds (on one number of axes). It packs each Shepherd's settings
    when built and again when alpha, gamma, target or the weights change; the Shepherds
    themselves are fixed (a Multi-Shepherd builds a new stack on add and remove).
    Attention weights are applied by the Shepherds' own path, so `usable` is False while
    any Shepherd has them."""

    def __init__(self, shepherds: list):
        self.shepherds = list(shepherds)
        self._runs = np.arange(shepherds[0].num_runs)
        self._no_a_star = np.zeros(shepherds[0].num_runs, np.intp)
        self._all_valid = np.ones(shepherds[0].num_runs, np.bool_)
        # -0.0, the start of a field's sum (`kernels.empty_field`), (E, A)
        self._empty_field = compiled.empty_field(
            shepherds[0].num_runs, shepherds[0].rules.num_actions
        )
        self._generation = -1  # of the packed parameters: placements' memo key
        self.stale = True  # set by the Shepherds and tables at a watched assignment
        self._pack()
        self._look()

    def _settings(self) -> list[tuple]:
        """What the packed parameters were made from, per Shepherd (compared after a
        `tables.Watched` assignment to one of them: one C-level attrgetter per Shepherd)."""
        return [_SETTINGS(s) for s in self.shepherds]

    def _pack(self) -> None:
        shepherds = self.shepherds
        self._packed_from = self._settings()
        self._generation += 1
        first = shepherds[0]
        dims = first.rules.dims
        self.dims = dims
        self.lows = np.stack([s.grid.low for s in shepherds])  # (R, D): tilings differ
        fparams, iparams, edges, contexts, padded, starts = [], [], [], [], [], []
        table = 0
        for s in shepherds:
            vgrid, k = s.velocity_grid, s.num_ids
            f = np.zeros(4 + 3 * dims)
            f[:4] = s.grid.bins, 1.0, s.green_weight, s.red_weight
            f[compiled.F_AXES : compiled.F_AXES + dims] = s.grid._scale
            i = np.zeros(compiled.NUM_IPARAMS, np.intp)
            i[compiled.I_RED_SCALE] = s.red_scale == "green_share"
            i[compiled.I_VCELLS] = 1 if vgrid is None else vgrid.num_cells
            if hasattr(vgrid, "edges"):  # `shepherd.agents.grid.EdgeGrid`
                i[compiled.I_VKIND] = compiled.VKIND_EDGES
                i[compiled.I_EDGES] = sum(len(x) for x in edges)
                i[compiled.I_EDGES_END] = i[compiled.I_EDGES] + len(vgrid.edges)
                edges.append(vgrid.edges)
            elif vgrid is not None:
                i[compiled.I_VKIND] = compiled.VKIND_UNIFORM
                f[1] = vgrid.bins
                f[compiled.F_AXES + dims : compiled.F_AXES + 2 * dims] = vgrid.low
                f[compiled.F_AXES + 2 * dims :] = vgrid._scale
            i[compiled.I_TABLE], table = table, table + k
            i[compiled.I_STARTS] = sum(len(x) for x in starts)
            layout = s.table.layout()
            i[compiled.I_SHARED], i[compiled.I_CENTRE] = layout.shared, layout.centre
            i[compiled.I_WIDTH] = layout.width
            contexts.append(layout.contexts)
            padded.append(layout.padded)
            starts.append(layout.starts)
            i[compiled.I_STARTS_END] = i[compiled.I_STARTS] + len(starts[-1])
            fparams.append(f)
            iparams.append(i)
        self.fparams, self.iparams = np.stack(fparams), np.stack(iparams)
        self.edges = np.concatenate(edges) if edges else np.zeros(1)
        self.contexts = np.concatenate(contexts).astype(np.intp)
        self.padded = np.concatenate(padded).astype(np.intp)
        self.starts = np.concatenate(starts).astype(np.intp)
        self.alphas = np.array([s.q.dtype.type(s.alpha) for s in shepherds])
        self.gammas = np.array([s.q.dtype.type(s.gamma) for s in shepherds])
        self.targets = np.array([compiled.TARGET_CODES[s.target] for s in shepherds], np.intp)
        self.powers = np.stack([s.powers() for s in shepherds])  # (R, n + 1), n-step only

    def _regamma(self, settings: list[tuple]) -> None:
        """Only the discounts changed: the packed gammas (and n-step powers) anew, the rest
        and the placements' memo (`_generation`) as they were."""
        self._packed_from = settings
        self.gammas = np.array([s.q.dtype.type(s.gamma) for s in self.shepherds])
        self.powers = np.stack([s.powers() for s in self.shepherds])

    @staticmethod
    def fits(shepherds: list) -> bool:
        """Whether the Shepherds can share a FusedStack: one number of axes, one Q dtype
        and rank (the tables go to numba as one tuple). Their boxes may differ (offset
        tilings, `shepherd.agents.tiles`). Whether they run on numba at all is
        `shepherd.agents.backend.fused_stack`'s to say."""
        first = shepherds[0]
        return all(s.grid.dims == first.grid.dims and s.q.dtype == first.q.dtype for s in shepherds)

    def _look(self) -> None:
        """Read the Shepherds again: repack if a setting changed, the tables and whether
        any has attention weights. Only after an assignment to a Shepherd or its table
        (`stale`, set by `tables.Watched`): comparing every Shepherd's settings twice a
        step cost ~1 us a Shepherd."""
        self.stale = False
        for shepherd in self.shepherds:  # again: a table may have been replaced
            shepherd.watch(self)
            shepherd.table.watch(self)
        settings = self._settings()
        if settings != self._packed_from:
            if _without_gamma(settings) == _without_gamma(self._packed_from):
                self._regamma(settings)  # a decision's own discount (agents/decisions.py)
            else:
                self._pack()
        self._qs = tuple(s.table.q for s in self.shepherds)
        self._kernel_qs = padded_tables(self._qs)
        self._attention = any(s.attention is not None for s in self.shepherds)

    def refresh(self) -> FusedStack:
        """Repack if a setting changed (what `usable` does, without the attention check:
        the n-step learning path uses the stack whatever the attention)."""
        if self.stale:
            self._look()
        return self

    @property
    def usable(self) -> bool:
        if self.stale:
            self._look()
        return not self._attention

    @property
    def qs(self) -> tuple[np.ndarray, ...]:
        """Every Shepherd's q (E, rows, A, columns), as of the last look."""
        if self.stale:
            self._look()
        return self._qs

    @property
    def kernel_qs(self) -> tuple[np.ndarray, ...]:
        """`qs` padded for the kernels (`padded_tables`)."""
        if self.stale:
            self._look()
        return self._kernel_qs

    def index(self, placement) -> tuple[np.ndarray, ...]:
        """rows (R, E), cells (R, E), cols (R, E, C), weights (R, E, C) of a Placement,
        made once per observation (`place_stack`)."""
        key = ("fused", id(self), self._generation)
        if key not in placement.memo:
            view = placement.view
            r, e, c = len(self.shepherds), view.num_runs, view.num_goals
            rows, cells = np.empty((r, e), np.intp), np.empty((r, e), np.intp)
            cols, weights = np.empty((r, e, c), np.intp), np.empty((r, e, c))
            compiled.place_stack(
                view.point,
                view.velocity,
                view.goals,
                view.good,
                self.lows,
                self.fparams,
                self.iparams,
                self.edges,
                self.contexts,
                self.padded,
                rows,
                cells,
                cols,
                weights,
            )
            placement.memo[key] = (rows, cells, cols, weights)
        return placement.memo[key]

    def field(self, placement, priorities: np.ndarray) -> np.ndarray:
        """(E, A) sum over the Shepherds of priority x field, in the numpy path's order."""
        rows, _, cols, weights = self.index(placement)
        out = self._empty_field.copy()  # a copy of the template: faster than np.full
        compiled.add_fields(out, self.kernel_qs, rows, cols, weights, priorities)
        return out

    def fields(self, placement) -> np.ndarray:
        """(E, R, A) each Shepherd's own field (the lexicographic combination's input)."""
        rows, _, cols, weights = self.index(placement)
        e, a = placement.num_runs, self.shepherds[0].rules.num_actions
        out = np.full((e, len(self.shepherds), a), -0.0)  # -0.0: see `kernels.empty_field`
        compiled.stack_fields(out, self.kernel_qs, rows, cols, weights)
        return out

    def lexicographic(self, placement, order: np.ndarray, tolerance: float) -> np.ndarray:
        """(E, A) bool: the actions left after each Shepherd in `order` keeps those within
        `tolerance` of its best (`MultiShepherd`'s lexicographic mode), compiled."""
        fields = self.fields(placement)
        candidates = np.ones((fields.shape[0], fields.shape[2]), np.bool_)
        compiled.lexicographic(fields, order, float(tolerance), candidates)
        return candidates

    def learn(self, before, after, actions, runs=None, a_star=None) -> None:
        """Every Id of every Shepherd from (s, a, s') of the listed runs (default all)."""
        rows_tm1, cells_tm1, _, _ = self.index(before)
        rows_t, cells_t, _, _ = self.index(after)
        compiled.td_updates(
            self.kernel_qs,
            self._runs if runs is None else runs,
            np.asarray(actions, np.intp),
            self._no_a_star if a_star is None else np.asarray(a_star, np.intp),
            rows_tm1,
            cells_tm1,
            rows_t,
            cells_t,
            self.iparams,
            self.starts,
            self.padded,
            self.alphas,
            self.gammas,
            self.targets,
        )

    def push_learn(self, ring, before, after, actions, valid) -> None:
        """`NStepRing.push` of (s, a, s') and every Shepherd's updates of the windows due,
        in one compiled call (`kernels.nstep_stack`): the same updates as `learn_n` of
        each window `push` returns."""
        rows_tm1, cells_tm1 = self.index(before)[:2]
        rows_t, cells_t = self.index(after)[:2]
        if valid is None:
            valid = self._all_valid
        compiled.nstep_stack(
            self.kernel_qs,
            ring.rows,
            ring.cells,
            ring.actions,
            ring.open,
            ring.t,
            np.asarray(valid, np.bool_),
            rows_tm1,
            cells_tm1,
            np.asarray(actions, np.intp),
            rows_t,
            cells_t,
            self.iparams,
            self.starts,
            self.padded,
            self.alphas,
            self.powers,
            self.targets,
            self.shepherds[0].n_step_max,  # one for the stack (`execution._ring`)
        )
        ring.t += 1
