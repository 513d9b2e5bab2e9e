"""Shepherds: N x N Ids acting on their Q-field (`shepherd.agents.multi` combines several)."""

from __future__ import annotations

import numpy as np

from shepherd.agents import backend
from shepherd.agents.backend import weighted_sum
from shepherd.agents.base import Agent, RunDraws, choose, draws_per_step, run_generators
from shepherd.agents.execution import ShepherdExecution
from shepherd.agents.grid import EdgeGrid, Grid, tiling_grid
from shepherd.agents.ids import DenseTable, check_target
from shepherd.agents.nstep import check_n_step, powers
from shepherd.agents.placement import Placement, PlacementCache, as_view
from shepherd.agents.shared_ids import SharedTable
from shepherd.agents.tables import Table, Watched
from shepherd.checks import finite_number, positive_int, probability
from shepherd.env.waterworld.rules import Rules

#: how a red creep's weight is set: `red_weight` as it is, or times the share of green
#: creeps on the board (a board of reds pushes less: its one green must be reached)
RED_SCALES = ("fixed", "green_share")


class Shepherd(Watched, Agent):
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

    `act` and `learn` take WaterWorld's (E, obs) observations or any game's
    `shepherd.env.view.WorldView` (its goals are the creeps, good ones green); `field_at`
    and `learn_at` take the `Placement` of one, for a MultiShepherd that places once for all.

    Args:
        resolution: N >= 1; the paper uses 3 to 90.
        rules: the game's constants (`shepherd.env.Rules`).
        num_runs: E independent runs stepped together.
        rng: the runs' generators (see `shepherd.agents.base.run_generators`).
        alpha, gamma: learning rate and discount (0.2, 0.9: the plain reading of the
            paper, docs/reproduction.md).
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
        n_step: n >= 1, the horizon of every Id's target (`shepherd.agents.nstep`): 1 (the
            default) is the paper's one-step Q-learning; n > 1 updates (s_t, a_t) once
            s_{t+n} is known, uncorrected off-policy. Not with target "combined".
        n_step_max: with n_step > 1, the target is the max over the horizons 1..n of the
            h-step targets instead of the n-step one (`shepherd.agents.nstep`).
        shift: the grid moved down by this fraction of a cell, in [0, 1), or by one such
            fraction per axis, with one more bin per axis
            (`shepherd.agents.grid.tiling_grid`): one offset tiling of a
            `shepherd.agents.tiles.TiledShepherd`. 0 (the default): the paper's grid.
        dtype: Q's dtype; float32 halves memory and traffic, float64 for exact checks.
        kernels: "numpy" or "numba" (`shepherd.agents.backend`: the same arithmetic compiled,
            so the choice changes the speed, never a result); None: numba if installed.
    """

    #: what a compiled stack packs or checks: assigning one makes it look again
    WATCHED = frozenset(
        {"alpha", "gamma", "target", "green_weight", "red_weight", "red_scale", "table"}
        | {"attention"}
    )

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
        shift: float = 0.0,
        dtype="float32",
        kernels: str | None = None,
        n_step: int = 1,
        n_step_max: bool = False,
    ):
        self.resolution = positive_int("resolution", resolution)
        self.kernels = backend.choose(kernels)
        self.rules = rules
        self.num_runs = positive_int("num_runs", num_runs)
        self.alpha = probability("alpha", alpha)
        self.gamma = probability("gamma", gamma)
        self.epsilon = probability("epsilon", epsilon)
        self.target = check_target(target)
        self.n_step = check_n_step(n_step, self.target)
        if not isinstance(n_step_max, (bool, np.bool_)):
            raise ValueError(f"n_step_max must be true or false, got {n_step_max!r}")
        self.n_step_max = bool(n_step_max)
        self.green_weight = finite_number("green_weight", green_weight)
        self.red_weight = finite_number("red_weight", red_weight)
        if red_scale not in RED_SCALES:
            raise ValueError(f"red_scale must be one of {RED_SCALES}, got {red_scale!r}")
        self.red_scale = red_scale
        d = rules.dims
        if isinstance(shift, list | tuple | np.ndarray):  # one per axis
            self.shift = tuple(finite_number("shift", x) for x in shift)
        else:
            self.shift = finite_number("shift", shift)
        self.grid = tiling_grid(self.resolution, np.zeros(d), rules.player_max, self.shift)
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
        self.shared = bool(shared)
        table = SharedTable if shared else DenseTable
        self.table: Table = table(self.grid, v, self.num_runs, rules.num_actions, q_init, dtype)
        self.attention: np.ndarray | None = None  # (K,) multiplier of each Id's weight
        self.draws = RunDraws(run_generators(rng, self.num_runs), draws_per_step(rules.num_actions))
        self._runs = np.arange(self.num_runs)
        self._place = PlacementCache(dims=d)  # for act and learn; a MultiShepherd has its own
        self._powers: tuple = (None, None)  # (gamma, n), gamma^i: `powers`
        self.execution = ShepherdExecution(self)

    @property
    def q(self) -> np.ndarray:
        """The Ids' Q-values (E, rows, A, columns) (`shepherd.agents.tables`)."""
        return self.table.q

    @property
    def num_ids(self) -> int:
        return self.grid.num_cells

    def states(self, obs) -> np.ndarray:
        """(E, obs) -> (E,) the state: the player's cell (times its velocity cell)."""
        placement = self._place(obs)
        cell = placement.cells(self.grid)[:, 0]
        if self.velocity_grid is None:
            return cell
        return cell * self.velocity_grid.num_cells + placement.velocity_cells(self.velocity_grid)

    def _velocity_cells(self, placement: Placement) -> np.ndarray | None:
        """(E,) the player's velocity cell, None without velocity bins."""
        if self.velocity_grid is None:
            return None
        return placement.velocity_cells(self.velocity_grid)

    def rows(self, placement: Placement) -> np.ndarray:
        """(E,) the rows of the table at the player's state (`Table.rows`)."""
        key = ("rows", id(self))  # an observation's rows serve act, then learn twice
        if key not in placement.memo:
            cells = placement.cells(self.grid)[:, 0]
            placement.memo[key] = self.table.rows(cells, self._velocity_cells(placement))
        return placement.memo[key]

    def field_index(self, placement: Placement) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The creeps' weights w (E, C) and where their Ids' Q-values at the state lie:
        q[e, rows[e], :, cols[e, c]] for rows (E,) and cols (E, C) (`Table`)."""
        cells = placement.cells(self.grid)
        w = self._creep_weights(placement, cells[:, 1:])
        return w, self.rows(placement), self.table.columns(cells[:, 1:], cells[:, 0])

    def field_terms(self, placement: Placement) -> tuple[np.ndarray, np.ndarray]:
        """The creeps' weights w (E, C) and their Ids' Q-values at the state (E, C, A):
        W_k is the sum of w over the creeps in cell k, and the field is sum_c w_c Q_c."""
        w, rows, cols = self.field_index(placement)
        q = self.table.q
        if self.num_runs == 1:  # basic indexing first: one small gather instead of four
            return w, q[0, rows[0]][:, cols[0]].T[None]
        return w, q[self._runs[:, None], rows[:, None], :, cols]

    def _creep_weights(self, placement: Placement, ids: np.ndarray) -> np.ndarray:
        """(E, C) each creep's weight times the attention of its Id (ids (E, C))."""
        w = placement.weights(self.green_weight, self.red_weight, self.red_scale)
        return w if self.attention is None else w * self.attention[ids]

    def field(self, obs) -> np.ndarray:
        """(E, obs) -> (E, A) the Q-field sum_k W_k Q_k(s, .) at each run's state."""
        return self.execution.field(self._place(obs))

    def field_at(self, placement: Placement) -> np.ndarray:
        """`field` of a Placement."""
        return self.execution.field(placement)

    def field_map(self, obs, run: int = 0) -> np.ndarray:
        """(E, obs) -> (K, A) run `run`'s Q-field with the player put in each cell k in
        turn, the creeps, attention and (with `velocity_bins`) velocity cell as they are:
        row k is what `field` would give were the player in cell k. For viewers
        (`shepherd.viz.watch`); it reads only the creeps' Ids, so N90 costs a (K, C, A) gather."""
        # not the cache: a viewer must not evict the learner's
        placement = Placement(as_view(obs, self.rules.dims))
        creeps = placement.cells(self.grid)[:, 1:]
        ids, w = creeps[run], self._creep_weights(placement, creeps)[run]  # (C,) each
        cells = np.arange(self.num_ids)
        vel = self._velocity_cells(placement)
        vel = None if vel is None else vel[run]
        rows = self.table.rows(cells, vel)  # (K,)
        cols = self.table.columns(np.broadcast_to(ids, (len(cells), len(ids))), cells)
        q_s = self.table.q[run][rows[:, None], :, cols]  # (K, C, A)
        return weighted_sum_rows(w, q_s)

    def act(self, obs) -> np.ndarray:
        return choose(self.field(obs), self.epsilon, self.draws.next())

    def learn(self, obs, actions, rewards, next_obs, valid=None, a_star=None) -> None:
        """Update all Ids from (s, a, s'); the game's reward is not used (each Id has its
        own cumulant). `a_star`: the combined agent's greedy action at s' (target
        "combined"; default: this Shepherd's own, ties to the lowest action)."""
        before, after = self._place(obs), self._place(next_obs)
        if self.target == "combined" and a_star is None:
            a_star = self.field_at(after).argmax(axis=1)
        self.execution.learn(before, after, actions, valid, a_star)

    def learn_at(self, before: Placement, actions, after: Placement, valid=None, a_star=None):
        """`learn` from the Placements of s and s'."""
        if self.target == "combined" and a_star is None:
            a_star = self.field_at(after).argmax(axis=1)
        self.execution.learn(before, after, actions, valid, a_star)

    def powers(self) -> np.ndarray:
        """(n_step + 1,) gamma^i in Q's dtype (`nstep.powers`), for the current gamma."""
        key = (self.gamma, self.n_step)
        if self._powers[0] != key:
            self._powers = (key, powers(self.gamma, self.n_step, self.q.dtype))
        return self._powers[1]


def weighted_sum_rows(w: np.ndarray, q_s: np.ndarray) -> np.ndarray:
    """w (C,) and q_s (K, C, A) -> (K, A): `weighted_sum` with the same weights in every row."""
    return weighted_sum(np.broadcast_to(w, q_s.shape[:2]), q_s)
