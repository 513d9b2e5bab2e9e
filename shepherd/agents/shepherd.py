"""Shepherds: N x N Ids acting on a Q-field, and Multi-Shepherds combining resolutions."""

from __future__ import annotations

import functools

import numpy as np

from shepherd.agents.base import Agent, RunDraws, choose, draws_per_step, run_generators
from shepherd.agents.fast import kernels as compiled
from shepherd.agents.fast.fused import FusedStack
from shepherd.agents.grid import EdgeGrid, Grid, GridStack
from shepherd.agents.ids import check_target, init_q, td_update
from shepherd.agents.shared_ids import OffsetIndex, shared_td_update
from shepherd.checks import finite_number, positive_int, probability
from shepherd.env.rules import Rules
from shepherd.env.spaces import point_columns

COMBINATION_MODES = ("weighted", "lexicographic")
#: how a red creep's weight is set: `red_weight` as it is, or times the share of green
#: creeps on the board (a board of reds pushes less: its one green must be reached)
RED_SCALES = ("fixed", "green_share")


def weighted_sum(w: np.ndarray, q_s: np.ndarray) -> np.ndarray:
    """w (E, C) and q_s (E, C, A) -> (E, A) float64 sum over c of w_c q_c, added left to
    right (numpy adds a non-innermost axis in order; a BLAS matmul would not say in which
    order): the sum `shepherd.agents.fast.kernels.add_field` computes, bit for bit."""
    return (w[:, :, None] * q_s).sum(axis=1)


class Placement:
    """Where the player and the creeps of one batch of observations fall, per grid.

    Made once per observation and shared by every Shepherd that looks at it: the
    observation of step t serves acting at t, learning at t (as s') and at t + 1 (as s).
    Observations are [pos (D), vel (D), (is_good, centre (D)) x C] (`shepherd.env.spaces`).
    With a GridStack, the first cells asked of any of its grids places the points on all.
    """

    def __init__(self, obs: np.ndarray, dims: int = 2, stack: GridStack | None = None):
        self.obs, self.dims, self.stack = obs, dims, stack
        self._cells: dict[int, np.ndarray] = {}
        self._weights: dict[tuple, np.ndarray] = {}
        self.memo: dict[tuple, np.ndarray] = {}  # what a Shepherd derives, by (what, id)

    # computed on first use: the compiled path (`shepherd.agents.fast.fused`) reads obs directly
    @functools.cached_property
    def points(self) -> np.ndarray:
        """(E, 1 + C, D) the player's position and the creeps' centres."""
        columns, _ = point_columns(self.obs.shape[1], self.dims)
        return self.obs.take(columns, axis=1).reshape(len(self.obs), -1, self.dims)

    @functools.cached_property
    def good(self) -> np.ndarray:
        """(E, C) whether each creep is green."""
        return self.obs[:, 2 * self.dims :: 1 + self.dims] > 0.5

    def cells(self, grid: Grid) -> np.ndarray:
        """(E, 1 + C) cells on `grid`: column 0 the player's (the state), then the creeps'."""
        key = id(grid)
        if key not in self._cells:
            if self.stack is not None and any(g is grid for g in self.stack.grids):
                # every grid of the stack in a single pass
                for g, cells in zip(self.stack.grids, self.stack.cells(self.points)):
                    self._cells[id(g)] = cells
            else:
                self._cells[key] = grid.cells(self.points)
        return self._cells[key]

    def velocity_cells(self, grid: Grid) -> np.ndarray:
        """(E,) the player's velocity cell on `grid`."""
        key = ("velocity", id(grid))
        if key not in self._cells:
            self._cells[key] = grid.cells(self.obs[:, self.dims : 2 * self.dims])
        return self._cells[key]

    def weights(self, green: float, red: float, red_scale: str = "fixed") -> np.ndarray:
        """(E, C) each creep's weight, `green` or `red` by its colour; with red_scale
        "green_share", red times the run's number of green creeps / C."""
        key = (green, red, red_scale)
        if key not in self._weights:
            if red_scale == "green_share":
                share = self.good.sum(axis=1) / self.good.shape[1]  # (E,) float64
                red = red * share[:, None]
            self._weights[key] = np.where(self.good, green, red)
        return self._weights[key]


class _PlacementCache:
    """The Placements of the last two observations seen, matched by identity."""

    def __init__(self, stack: GridStack | None = None, dims: int = 2):
        self.stack, self.dims = stack, dims
        self._recent: list[Placement] = []

    def __call__(self, obs: np.ndarray) -> Placement:
        for placement in self._recent:
            if placement.obs is obs:
                return placement
        placement = Placement(obs, self.dims, self.stack)
        self._recent = [placement] + self._recent[:1]
        return placement


class Shepherd(Agent):
    """N x N Ids over the player's reachable box, one per cell, acting on their Q-field.

    The state is the player's cell on an N x N grid over [0, W - 2r]^2, the range its
    position can take, so every cell (every Id's goal) is reachable. Creeps are placed on
    the same grid by their centres (a creep is caught when the player's position comes
    within about 2r of its centre; centres past the box fall in the edge cells). Each
    creep adds `green_weight` or `red_weight` to the weight W of the Id of its cell, times
    that Id's `attention` (None: all 1; assign a (K,) array to change which Ids are
    listened to, at any step). The Q-field is Q(s, .) = sum_k W_k Q_k(s, .), and the action
    is its argmax (uniform tie-break) with epsilon-greedy exploration. Every Id learns from
    every transition, off-policy (see `shepherd.agents.ids`). On a game of D axes
    (`rules.dims`, docs/dimensions.md) the grid is N^D cells over [0, size - 2r] per axis:
    K = N^D Ids and A = 2D + 1 actions.

    Args:
        resolution: N >= 1; the paper uses 3 to 90.
        rules: the game's constants (`shepherd.env.Rules`).
        num_runs: E independent runs stepped together.
        rng: the runs' generators (see `shepherd.agents.base.run_generators`).
        alpha, gamma: learning rate and discount (0.2, 0.9: the plain reading of the
            paper, `calibration.md`).
        epsilon: exploration rate (0.05).
        target: bootstrap, "max" (the paper's Q-learning), "mean" or "combined".
        q_init: initial Q-value (0: no prior knowledge, as in the paper).
        green_weight, red_weight: attention weight per green / red creep (+1 pulls, -1
            pushes).
        red_scale: "fixed" (the paper's) or "green_share": each red creep weighs
            red_weight x (green creeps on the board) / C, so a board of reds pushes less
            and the player goes through them to its few greens (not in the paper).
        velocity_bins: V > 1 adds the player's velocity to the state, V bins per axis over
            [-velocity_scale, velocity_scale] (default 3 thrusts, 0.75 W px/s): S = K V^D
            states (K V^2 in PLE's two axes). The paper's state is the position only
            (V = 1, the default); with inertia, where a thrust takes the player depends
            on its velocity.
        velocity_edges: instead of V uniform bins, bins per axis cut at these px/s (e.g.
            [-100, -36, -12, 12, 36, 100]: fine near rest, where braking is decided,
            coarse at speed); velocity_bins must then be len(velocity_edges) + 1.
        shared: the Ids share one table by the goal's offset from the player's cell and
            the walls that cell touches, Q_k(s, v, a) = Q(k - s, walls(s), v, a)
            (`shepherd.agents.shared_ids`): (E, 9 V^2, A, (2N-1)^2) instead of (E, K V^2, A, K)
            (3^D V^D and (2N-1)^D on D axes).
            Not in the paper (False, the default); docs/tuning.md has how it fared.
        dtype: Q's dtype; float32 halves memory and traffic, float64 for exact checks.
        kernels: "numpy" or "numba" (`shepherd.agents.fast.kernels`: the same arithmetic compiled,
            so the choice changes the speed, never a result); None: numba if installed.
    """

    def __init__(
        self,
        resolution: int,
        rules: Rules,
        num_runs: int = 1,
        rng=None,
        alpha: float = 0.2,
        gamma: float = 0.9,
        epsilon: float = 0.05,
        target: str = "max",
        q_init: float = 0.0,
        green_weight: float = 1.0,
        red_weight: float = -1.0,
        red_scale: str = "fixed",
        velocity_bins: int = 1,
        velocity_scale: float | None = None,
        velocity_edges=None,
        shared: bool = False,
        dtype="float32",
        kernels: str | None = None,
    ):
        self.resolution = positive_int("resolution", resolution)
        self.kernels = compiled.check_kernels(kernels)
        self.rules = rules
        self.num_runs = positive_int("num_runs", num_runs)
        self.alpha = probability("alpha", alpha)
        self.gamma = probability("gamma", gamma)
        self.epsilon = probability("epsilon", epsilon)
        self.target = check_target(target)
        self.green_weight = finite_number("green_weight", green_weight)
        self.red_weight = finite_number("red_weight", red_weight)
        if red_scale not in RED_SCALES:
            raise ValueError(f"red_scale must be one of {RED_SCALES}, got {red_scale!r}")
        self.red_scale = red_scale
        d = rules.dims
        self.grid = Grid(self.resolution, np.zeros(d), rules.player_max)
        k = self.grid.num_cells
        self.velocity_grid = None
        if velocity_edges is not None:
            self.velocity_grid = EdgeGrid(velocity_edges, d)
            if velocity_bins != self.velocity_grid.bins:
                raise ValueError(
                    f"velocity_edges {self.velocity_grid.edges.tolist()} make "
                    f"{self.velocity_grid.bins} bins per axis; velocity_bins must "
                    f"match, got {velocity_bins!r}"
                )
        elif positive_int("velocity_bins", velocity_bins) > 1:
            scale = 3 * rules.speed if velocity_scale is None else velocity_scale
            scale = finite_number("velocity_scale", scale)
            if scale <= 0:
                raise ValueError(f"velocity_scale must be positive, got {scale!r}")
            self.velocity_grid = Grid(velocity_bins, [-scale] * d, [scale] * d)
        v = 1 if self.velocity_grid is None else self.velocity_grid.num_cells
        q_init = finite_number("q_init", q_init)
        if not isinstance(shared, (bool, np.bool_)):
            raise ValueError(f"shared must be true or false, got {shared!r}")
        self.offsets = OffsetIndex(self.grid) if shared else None
        a = rules.num_actions
        if shared:  # (E, 3^D V, A, O): one table for all Ids, by offset and context
            self._context = self.offsets.wall_context * v  # (K,), added to the velocity cell
            self.q = init_q(
                self.num_runs,
                self.offsets.num_contexts * v,
                a,
                self.offsets.num_offsets,
                q_init,
                np.dtype(dtype),
            )
        else:
            self.q = init_q(self.num_runs, k * v, a, k, q_init, np.dtype(dtype))
        self.attention: np.ndarray | None = None  # (K,) multiplier of each Id's weight
        self.draws = RunDraws(run_generators(rng, self.num_runs), draws_per_step(rules.num_actions))
        self._runs = np.arange(self.num_runs)
        self._place = _PlacementCache(dims=d)
        self._fused = FusedStack([self]) if self.kernels == "numba" else None
        self._unit_priority = np.ones(1)

    @property
    def num_ids(self) -> int:
        return self.grid.num_cells

    def states(self, obs: np.ndarray) -> np.ndarray:
        """(E, obs) -> (E,) the state: the player's cell (times its velocity cell)."""
        return self._state(self._place(obs))

    def _state(self, placement: Placement) -> np.ndarray:
        cell = placement.cells(self.grid)[:, 0]
        if self.velocity_grid is None:
            return cell
        key = ("state", id(self))  # an observation's state serves act, then learn twice
        if key not in placement.memo:
            placement.memo[key] = cell * self.velocity_grid.num_cells + placement.velocity_cells(
                self.velocity_grid
            )
        return placement.memo[key]

    def _velocity(self, placement: Placement) -> np.ndarray:
        """(E,) the player's velocity cell (all 0 without velocity_bins); for shared Ids
        combined with the cell's wall context, the table's second index."""
        key = ("velocity", id(self))
        if key not in placement.memo:
            placement.memo[key] = self._velocity_row(placement)
        return placement.memo[key]

    def _velocity_row(self, placement: Placement) -> np.ndarray:
        if self.velocity_grid is None:
            v = np.zeros(len(placement.obs), np.intp)
        else:
            v = placement.velocity_cells(self.velocity_grid)
        if self.offsets is not None:  # which walls the player's cell touches
            v = v + self._context[placement.cells(self.grid)[:, 0]]
        return v

    def field_index(self, placement: Placement) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The creeps' weights w (E, C) and where their Ids' Q-values at the state lie:
        q[e, rows[e], :, cols[e, c]] for rows (E,) and cols (E, C). Dense Ids: the state
        and the creeps' cells; shared Ids: the velocity context and the creeps' offsets."""
        cells = placement.cells(self.grid)
        w = self._creep_weights(placement, cells[:, 1:])
        if self.offsets is not None:
            return w, self._velocity(placement), self.offsets.offsets(cells[:, 1:], cells[:, 0])
        return w, self._state(placement), cells[:, 1:]

    def field_terms(self, placement: Placement) -> tuple[np.ndarray, np.ndarray]:
        """The creeps' weights w (E, C) and their Ids' Q-values at the state (E, C, A):
        W_k is the sum of w over the creeps in cell k, and the field is sum_c w_c Q_c."""
        w, rows, cols = self.field_index(placement)
        if self.num_runs == 1:  # basic indexing first: one small gather instead of four
            return w, self.q[0, rows[0]][:, cols[0]].T[None]
        return w, self.q[self._runs[:, None], rows[:, None], :, cols]

    def _creep_weights(self, placement: Placement, ids: np.ndarray) -> np.ndarray:
        """(E, C) each creep's weight times the attention of its Id (ids (E, C))."""
        w = placement.weights(self.green_weight, self.red_weight, self.red_scale)
        return w if self.attention is None else w * self.attention[ids]

    def field(self, obs: np.ndarray) -> np.ndarray:
        """(E, obs) -> (E, A) the Q-field sum_k W_k Q_k(s, .) at each run's state."""
        return self._field(self._place(obs))

    def _field(self, placement: Placement) -> np.ndarray:
        if self._fused is not None and self._fused.usable:
            return self._fused.field(placement, self._unit_priority)
        if self.kernels == "numba":
            out = compiled.empty_field(self.num_runs, self.rules.num_actions)
            self._add_field(out, placement, 1.0)
            return out
        return weighted_sum(*self.field_terms(placement))

    def _add_field(self, out: np.ndarray, placement: Placement, priority: float) -> None:
        """out (E, A) += priority x this Shepherd's field, compiled (`kernels.add_field`)."""
        w, rows, cols = self.field_index(placement)
        compiled.add_field(out, self.q, rows, cols, w, priority)

    def field_map(self, obs: np.ndarray, run: int = 0) -> np.ndarray:
        """(E, obs) -> (K, A) run `run`'s Q-field with the player put in each cell k in
        turn, the creeps, attention and (with `velocity_bins`) velocity cell as they are:
        row k is what `field` would give were the player in cell k. For viewers
        (`shepherd.viz.watch`); it reads only the creeps' Ids, so N90 costs a (K, C, A) gather."""
        placement = Placement(obs, self.rules.dims)  # not the cache: a viewer must not
        # evict the learner's
        creeps = placement.cells(self.grid)[:, 1:]
        ids, w = creeps[run], self._creep_weights(placement, creeps)[run]  # (C,) each
        vel = 0 if self.velocity_grid is None else placement.velocity_cells(self.velocity_grid)[run]
        if self.offsets is not None:  # the player in cell k sees creep c at offset c - k
            cells = np.arange(self.num_ids)
            tables = self._context[cells] + vel
            offsets = self.offsets.offsets(np.broadcast_to(ids, (len(cells), len(ids))), cells)
            q_s = self.q[run][tables[:, None], :, offsets]  # (K, C, A)
            return weighted_sum(np.broadcast_to(w, (len(cells), len(w))), q_s)
        states = np.arange(self.num_ids)
        if self.velocity_grid is not None:
            states = states * self.velocity_grid.num_cells + vel
        q_s = self.q[run][states[:, None], :, ids[None, :]]  # (K, C, A)
        return weighted_sum(np.broadcast_to(w, (len(states), len(w))), q_s)

    def act(self, obs: np.ndarray) -> np.ndarray:
        return choose(self.field(obs), self.epsilon, self.draws.next())

    def learn(self, obs, actions, rewards, next_obs, valid=None, a_star=None) -> None:
        """Update all Ids from (s, a, s'); the game's reward is not used (each Id has its
        own cumulant). `a_star`: the combined agent's greedy action at s' (target
        "combined"; default: this Shepherd's own, ties to the lowest action)."""
        before, after = self._place(obs), self._place(next_obs)
        if self.target == "combined" and a_star is None:
            a_star = self.field(next_obs).argmax(axis=1)
        if self._fused is not None and self._fused.usable:
            runs = None if valid is None or np.all(valid) else np.flatnonzero(valid)
            self._fused.learn(before, after, actions, runs, a_star)
            return
        if self.offsets is None:  # states s, s' and the Id whose cell s' is in
            parts = [self._state(before), self._state(after), after.cells(self.grid)[:, 0]]
        else:  # cells and velocity cells of s and s'
            parts = [
                before.cells(self.grid)[:, 0],
                self._velocity(before),
                after.cells(self.grid)[:, 0],
                self._velocity(after),
            ]
        runs, actions = self._runs, np.asarray(actions, np.intp)
        if valid is not None and not np.all(valid):
            runs = np.flatnonzero(valid)
            parts = [p[runs] for p in parts]
            actions = actions[runs]
            a_star = None if a_star is None else a_star[runs]
        if self.offsets is None:
            s, s_next, goal = parts
            td_update(
                self.q,
                s,
                actions,
                s_next,
                goal,
                self.alpha,
                self.gamma,
                self.target,
                a_star,
                runs,
                self.kernels,
            )
        else:
            cell, vel, next_cell, next_vel = parts
            shared_td_update(
                self.q,
                self.offsets,
                cell,
                vel,
                actions,
                next_cell,
                next_vel,
                self.alpha,
                self.gamma,
                self.target,
                a_star,
                runs,
                self.kernels,
            )


class MultiShepherd(Agent):
    """Several Shepherds, each at its own resolution, combined by priority.

    Every Shepherd learns from every transition. Combination modes:
        "weighted": Q(s, .) = sum_r p_r field_r(s, .), then its argmax (the paper's
            prioritized sum);
        "lexicographic": the highest-priority Shepherd decides; among its actions within
            `tolerance` of its best, the next one decides, and so on; a tie that is left is
            broken at random.
    Shepherds can be added or removed at any step (`add`, `remove`) without touching what
    the others learned: the paper's dynamic composition.

    Args:
        shepherds: the component Shepherds (same number of runs).
        priorities: one number per Shepherd (default: all 1).
        mode: one of COMBINATION_MODES.
        tolerance: near-tie width for "lexicographic", in field units.
        epsilon: exploration of the combined policy.
        rng: the runs' generators for the combined policy's draws.
        kernels: how the combined field is summed, as for `Shepherd` (None: numba if
            installed); each Shepherd learns with its own.
    """

    def __init__(
        self,
        shepherds: list[Shepherd],
        priorities=None,
        mode: str = "weighted",
        tolerance: float = 1e-6,
        epsilon: float = 0.05,
        rng=None,
        kernels: str | None = None,
    ):
        if not shepherds:
            raise ValueError("a MultiShepherd needs at least one Shepherd")
        if mode not in COMBINATION_MODES:
            raise ValueError(f"mode must be one of {COMBINATION_MODES}, got {mode!r}")
        priorities = [1.0] * len(shepherds) if priorities is None else list(priorities)
        if len(priorities) != len(shepherds):
            raise ValueError(
                f"priorities must give one number per Shepherd: got "
                f"{len(priorities)} for {len(shepherds)} Shepherds"
            )
        self.mode = mode
        self.kernels = compiled.check_kernels(kernels)
        self.tolerance = finite_number("tolerance", tolerance)
        if self.tolerance < 0:  # then no action is near the best and the agent acts at random
            raise ValueError(f"tolerance must be a finite number >= 0, got {tolerance!r}")
        self.epsilon = probability("epsilon", epsilon)
        self.num_runs = shepherds[0].num_runs
        self.rules = shepherds[0].rules
        self.draws = RunDraws(
            run_generators(rng, self.num_runs), draws_per_step(self.rules.num_actions)
        )
        self.shepherds: list[Shepherd] = []
        self.priorities: list[float] = []
        self._priority_rows: tuple = (None, None)
        for shepherd, priority in zip(shepherds, priorities):
            self.add(shepherd, priority)

    @classmethod
    def of(
        cls,
        resolutions,
        rules: Rules,
        num_runs: int = 1,
        rng=None,
        priorities=None,
        mode: str = "weighted",
        tolerance: float = 1e-6,
        epsilon: float = 0.05,
        kernels: str | None = None,
        red_weights=None,
        **shepherd_args,
    ) -> MultiShepherd:
        """Build from resolutions, e.g. `MultiShepherd.of([3, 7, 23], rules)` (587 Ids).
        The Shepherds' own draws are unused inside; the combined policy uses `rng`.
        `red_weights`: one red weight per resolution instead of `red_weight` for all (e.g.
        [0, 0, -0.25]: the coarse Shepherds only pull, the fine one also dodges)."""
        resolutions = list(resolutions)
        red_weight = shepherd_args.pop("red_weight", -1.0)  # Shepherd's default
        red_weights = [red_weight] * len(resolutions) if red_weights is None else red_weights
        if len(red_weights) != len(resolutions):
            raise ValueError(
                f"red_weights must give one number per resolution: got "
                f"{len(red_weights)} for {resolutions}"
            )
        shepherds = [
            Shepherd(
                n,
                rules,
                num_runs,
                0,
                epsilon=epsilon,
                kernels=kernels,
                red_weight=red,
                **shepherd_args,
            )
            for n, red in zip(resolutions, red_weights)
        ]
        return cls(shepherds, priorities, mode, tolerance, epsilon, rng, kernels)

    @property
    def num_ids(self) -> int:
        return sum(s.num_ids for s in self.shepherds)

    def add(self, shepherd: Shepherd, priority: float = 1.0) -> None:
        """Attach a Shepherd from now on; it learns from the next transition."""
        if shepherd.num_runs != self.num_runs:
            raise ValueError(
                f"the Shepherd has {shepherd.num_runs} runs, this MultiShepherd {self.num_runs}"
            )
        if shepherd.rules.dims != self.rules.dims:
            raise ValueError(
                f"the Shepherd plays {shepherd.rules.dims} axes, this "
                f"MultiShepherd {self.rules.dims}"
            )
        priority = finite_number("priority", priority)
        self.shepherds.append(shepherd)
        self.priorities.append(priority)
        self._restack()

    def remove(self, index: int) -> Shepherd:
        """Detach Shepherd `index` and return it with what it learned."""
        if len(self.shepherds) == 1:
            raise ValueError("cannot remove the last Shepherd")
        self.priorities.pop(index)
        shepherd = self.shepherds.pop(index)
        shepherd._place = _PlacementCache(dims=self.rules.dims)
        self._restack()
        return shepherd

    def _restack(self) -> None:
        """One Placement per observation serves every Shepherd, placed on all grids at once."""
        grids = [s.grid for s in self.shepherds]
        same_box = all(grids[0].same_box(g) for g in grids[1:])
        self._place = _PlacementCache(
            GridStack(grids, self.kernels) if same_box else None, self.rules.dims
        )
        for shepherd in self.shepherds:
            shepherd._place = self._place
        fused = self.kernels == "numba" and FusedStack.fits(self.shepherds)
        self._fused = FusedStack(self.shepherds) if fused else None
        self._priority_array = np.asarray(self.priorities, np.float64)
        # the lexicographic order: highest priority first, ties in the order added
        self._order = np.argsort(-self._priority_array, kind="stable")
        self._any_combined = any(s.target == "combined" for s in self.shepherds)

    def fields(self, obs: np.ndarray) -> np.ndarray:
        """(E, obs) -> (E, R, A) every Shepherd's Q-field."""
        placement = self._place(obs)
        if self._fused is not None and self._fused.usable:
            return self._fused.fields(placement)
        return np.stack([s._field(placement) for s in self.shepherds], axis=1)

    def combined(self, obs: np.ndarray) -> np.ndarray:
        """(E, obs) -> (E, A) the prioritized sum of the fields (mode "weighted"): one sum
        over every Shepherd's creeps in turn, of weight x priority x Q."""
        placement = self._place(obs)
        if self._fused is not None and self._fused.usable:
            return self._fused.field(placement, self._priority_array)
        if self.kernels == "numba":
            out = compiled.empty_field(self.num_runs, self.rules.num_actions)
            for shepherd, priority in zip(self.shepherds, self.priorities):
                shepherd._add_field(out, placement, priority)
            return out
        terms = [s.field_terms(placement) for s in self.shepherds]
        # the Shepherds' creeps side by side, weights x priority
        w = np.concatenate([t[0] for t in terms], axis=1)
        w *= self._priority_row(terms[0][0].shape[1])
        return weighted_sum(w, np.concatenate([t[1] for t in terms], axis=1))

    def _priority_row(self, num_creeps: int) -> np.ndarray:
        """(R C,) each Shepherd's priority repeated over its creeps, made once per C."""
        key = (num_creeps, tuple(self.priorities))
        if self._priority_rows[0] != key:
            self._priority_rows = (
                key,
                np.repeat(np.asarray(self.priorities, np.float64), num_creeps),
            )
        return self._priority_rows[1]

    def _choose(self, obs: np.ndarray, u: np.ndarray, epsilon: float) -> np.ndarray:
        if self.mode == "weighted":
            return choose(self.combined(obs), epsilon, u)
        if self._fused is not None and self._fused.usable:
            candidates = self._fused.lexicographic(self._place(obs), self._order, self.tolerance)
        else:
            fields = self.fields(obs)
            candidates = np.ones(fields[:, 0].shape, bool)
            for r in self._order:
                f = np.where(candidates, fields[:, r], -np.inf)
                candidates &= f >= f.max(axis=1, keepdims=True) - self.tolerance
        # 1 on the candidates, 0 elsewhere: the argmax's ties are the candidates, drawn
        # as `choose` draws any tie (and with its one-run fast path)
        return choose(candidates.astype(np.float64), epsilon, u)

    def act(self, obs: np.ndarray) -> np.ndarray:
        return self._choose(obs, self.draws.next(), self.epsilon)

    def learn(self, obs, actions, rewards, next_obs, valid=None) -> None:
        if valid is not None and np.all(valid):
            valid = None  # checked once here, not once per Shepherd
        a_star = None
        if self._any_combined:
            # the greedy combined action at s', ties to the lowest (no draw is taken)
            a_star = self._choose(next_obs, np.ones((self.num_runs, self.draws.width)), 0.0)
        if self._fused is not None and self._fused.usable:
            runs = None if valid is None else np.flatnonzero(valid)
            self._fused.learn(self._place(obs), self._place(next_obs), actions, runs, a_star)
            return
        for shepherd in self.shepherds:
            shepherd.learn(obs, actions, rewards, next_obs, valid, a_star)
