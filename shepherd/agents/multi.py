"""Multi-Shepherds: several Shepherds, each at its own resolution, combined by priority."""

from __future__ import annotations

import numpy as np

from shepherd.agents import backend
from shepherd.agents.base import Agent, RunDraws, choose, draws_per_step, run_generators
from shepherd.agents.execution import StackExecution
from shepherd.agents.grid import GridStack
from shepherd.agents.placement import PlacementCache
from shepherd.agents.shepherd import Shepherd
from shepherd.agents.tiles import TiledShepherd, tiles_of
from shepherd.checks import finite_number, probability
from shepherd.env.waterworld.rules import Rules

COMBINATION_MODES = ("weighted", "lexicographic")


class MultiShepherd(Agent):
    """Several Shepherds, each at its own resolution, combined by priority.

    Every Shepherd learns from every transition. Combination modes:
        "weighted": Q(s, .) = sum_r p_r field_r(s, .), then its argmax (the paper's
            prioritized sum);
        "lexicographic": the highest-priority Shepherd decides; among its actions within
            `tolerance` of its best, the next one decides, and so on; a tie that is left is
            broken at random.
    Shepherds can be added or removed at any step (`add`, `remove`) without touching what
    the others learned: the paper's dynamic composition. A Shepherd added `silent` learns
    from every transition but is not listened to, until `listen` makes it a member.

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
        self.kernels = backend.choose(kernels)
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
        self.silent: list[Shepherd] = []  # learning, unheard (`add(..., silent=True)`)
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
        tilings=1,
        tiling_offsets: str = "diagonal",
        **shepherd_args,
    ) -> MultiShepherd:
        """Build from resolutions, e.g. `MultiShepherd.of([3, 7, 23], rules)` (587 Ids).
        The Shepherds' own draws are unused inside; the combined policy uses `rng`.
        `red_weights`: one red weight per resolution instead of `red_weight` for all (e.g.
        [0, 0, -0.25]: the coarse Shepherds only pull, the fine one also dodges).
        `tilings`: T for all, or one per resolution (e.g. [1, 1, 4]); a resolution with
        T > 1 is a `TiledShepherd` of T offset tilings (offset as `tiling_offsets` says:
        `shepherd.agents.tiles.TILING_OFFSETS`), with T = 1 a plain Shepherd."""
        resolutions = list(resolutions)
        tilings = _per_resolution("tilings", tilings, resolutions)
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
            if t == 1
            else TiledShepherd(
                n,
                rules,
                num_runs,
                0,
                t,
                kernels,
                tiling_offsets,
                epsilon=epsilon,
                red_weight=red,
                **shepherd_args,
            )
            for n, red, t in zip(resolutions, red_weights, tilings)
        ]
        return cls(shepherds, priorities, mode, tolerance, epsilon, rng, kernels)

    @property
    def num_ids(self) -> int:
        return sum(s.num_ids for s in self.shepherds)

    def add(self, shepherd: Shepherd, priority: float = 1.0, silent: bool = False) -> None:
        """Attach a Shepherd from now on; it learns from the next transition. `silent`: it
        only learns, and is not listened to until `listen`."""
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
        if silent:
            self.silent.append(shepherd)
            return
        self.shepherds.append(shepherd)
        self.priorities.append(priority)
        self._restack()

    def listen(self, shepherd: Shepherd, priority: float = 1.0) -> None:
        """Make a silent Shepherd a member with `priority`: it acts on what it learned."""
        self.silent = [s for s in self.silent if s is not shepherd]
        self.add(shepherd, priority)

    def remove(self, index: int) -> Shepherd:
        """Detach Shepherd `index` and return it with what it learned."""
        if len(self.shepherds) == 1:
            raise ValueError("cannot remove the last Shepherd")
        self.priorities.pop(index)
        shepherd = self.shepherds.pop(index)
        self._restack()
        return shepherd

    def _restack(self) -> None:
        """One Placement per observation serves every Shepherd, placed on all grids at once:
        the MultiShepherd's own cache, handed to the Shepherds' `field_at` and `learn_at`.
        A TiledShepherd member enters the stack as its T tilings, each at priority p / T
        (the weighted field) and averaged back into one field (`fields`)."""
        tiles = [t for s in self.shepherds for t in tiles_of(s)]
        sizes = [len(tiles_of(s)) for s in self.shepherds]
        self._place = PlacementCache(
            GridStack([t.grid for t in tiles], self.kernels), self.rules.dims
        )
        priorities = np.asarray(self.priorities, np.float64)
        flat = np.repeat(priorities / sizes, sizes)  # p / 1 is p: untiled stacks as before
        groups = sizes if max(sizes) > 1 else None
        self.execution = StackExecution(tiles, flat, self.kernels, groups)
        # the lexicographic order: highest priority first, ties in the order added
        self._order = np.argsort(-priorities, kind="stable")
        self._any_combined = any(s.target == "combined" for s in tiles)

    def fields(self, obs) -> np.ndarray:
        """(E, obs) -> (E, R, A) every Shepherd's Q-field."""
        return self.execution.fields(self._place(obs))

    def combined(self, obs) -> np.ndarray:
        """(E, obs) -> (E, A) the prioritized sum of the fields (mode "weighted"): one sum
        over every Shepherd's creeps in turn, of weight x priority x Q."""
        return self.execution.combined(self._place(obs))

    def _choose(self, obs, u: np.ndarray, epsilon: float) -> np.ndarray:
        placement = self._place(obs)
        if self.mode == "weighted":
            return choose(self.execution.combined(placement), epsilon, u)
        candidates = self.execution.candidates(placement, self._order, self.tolerance)
        # 1 on the candidates, 0 elsewhere: the argmax's ties are the candidates, drawn
        # as `choose` draws any tie (and with its one-run fast path)
        return choose(candidates.astype(np.float64), epsilon, u)

    def act(self, obs) -> np.ndarray:
        return self._choose(obs, self.draws.next(), self.epsilon)

    def learn(self, obs, actions, rewards, next_obs, valid=None) -> None:
        if valid is not None and np.all(valid):
            valid = None  # checked once here, not once per Shepherd
        a_star = None
        if self._any_combined:
            # the greedy combined action at s', ties to the lowest (no draw is taken)
            a_star = self._choose(next_obs, np.ones((self.num_runs, self.draws.width)), 0.0)
        before, after = self._place(obs), self._place(next_obs)
        self.execution.learn(before, after, actions, valid, a_star)
        for shepherd in self.silent:  # the same transition, off-policy, on their own path
            shepherd.learn_at(before, actions, after, valid, a_star)


def _per_resolution(key: str, value, resolutions: list) -> list:
    """One value for all resolutions, or a list of one per resolution."""
    if not isinstance(value, (list, tuple)):
        return [value] * len(resolutions)
    if len(value) != len(resolutions):
        raise ValueError(
            f"{key} must give one value per resolution: got {len(value)} for {resolutions}"
        )
    return list(value)
