"""Tile coding: one resolution's Shepherd as T offset tilings acting on their mean Q-field."""

from __future__ import annotations

import numpy as np

from shepherd.agents import backend
from shepherd.agents.base import Agent, RunDraws, choose, draws_per_step, run_generators
from shepherd.agents.execution import StackExecution
from shepherd.agents.grid import GridStack
from shepherd.agents.placement import Placement, PlacementCache
from shepherd.agents.shepherd import Shepherd
from shepherd.checks import positive_int
from shepherd.env.waterworld.rules import Rules

#: How the T tilings are offset: "diagonal", tiling t by t / T of a cell on every axis (all
#: tilings on the diagonal); "uneven", by (2d + 1) t / T mod 1 on axis d, Sutton & Barto's
#: displacement vector (1, 3, 5, ...) (2018, 9.5.4), which spreads them over the cell.
TILING_OFFSETS = ("diagonal", "uneven")


def tiling_shifts(tilings: int, offsets: str = "diagonal", dims: int = 2) -> list:
    """How far each tiling's grid moves, in cells: "diagonal" [t / T for t in 0..T - 1],
    one number per tiling for every axis; "uneven" one (D,) tuple per tiling, axis d by
    ((2d + 1) t mod T) / T (tiling 0: 0.0, the paper's grid)."""
    tilings = positive_int("tilings", tilings)
    if offsets not in TILING_OFFSETS:
        raise ValueError(f"tiling offsets must be one of {TILING_OFFSETS}, got {offsets!r}")
    if offsets == "diagonal":
        return [t / tilings for t in range(tilings)]
    return [0.0] + [
        tuple(((2 * d + 1) * t % tilings) / tilings for d in range(dims)) for t in range(1, tilings)
    ]


def tiles_of(member) -> list[Shepherd]:
    """A Multi-Shepherd member's Shepherds: a TiledShepherd's tilings, or the Shepherd."""
    return member.tiles if isinstance(member, TiledShepherd) else [member]


class TiledShepherd(Agent):
    """T Shepherds at one resolution N on offset tilings, acting on the mean of their
    Q-fields (tile coding, Sutton & Barto 2018, 9.5.4; Albus's CMAC).

    Tiling t is a whole `Shepherd` on the N x N grid moved down t / T of a cell on every
    axis (`shepherd.agents.grid.tiling_grid`: N + 1 bins per axis for t > 0): its own Ids,
    one per cell of its grid, its own table (dense or shared), learning from every
    transition on its own cells and bootstrapping on its own values. The field is the
    mean over t of sum_c w_c Q^t_c(s_t, .), each creep c in its cell of tiling t. Cells
    of width w shifted by w / T tell positions apart to w / T along the diagonal, so the
    mean field varies at N T per axis where one grid is flat over a cell, while each
    tiling learns at N's pace. T = 1 is one Shepherd on the paper's grid, step for step.

    Args:
        resolution: N >= 1.
        rules, num_runs, rng: as `Shepherd`'s (rng: the draws of acting alone; a
            Multi-Shepherd draws for its members).
        tilings: T >= 1.
        offsets: one of TILING_OFFSETS.
        kernels: as `Shepherd`'s; the tilings are one fused stack on "numba".
        **shepherd_args: every tiling's other arguments (`Shepherd`'s, not shift).
    """

    def __init__(
        self,
        resolution: int,
        rules: Rules,
        num_runs: int = 1,
        rng=None,
        tilings: int = 2,
        kernels: str | None = None,
        offsets: str = "diagonal",
        **shepherd_args,
    ):
        shifts = tiling_shifts(tilings, offsets, rules.dims)
        self.offsets = offsets
        self.tilings = len(shifts)
        self.kernels = backend.choose(kernels)
        self.tiles = [  # their own draws are unused: the TiledShepherd draws for all
            Shepherd(
                resolution, rules, num_runs, 0, kernels=self.kernels, shift=shift, **shepherd_args
            )
            for shift in shifts
        ]
        first = self.tiles[0]
        self.resolution, self.rules, self.num_runs = first.resolution, rules, first.num_runs
        self.epsilon, self.target, self.shared = first.epsilon, first.target, first.shared
        self.draws = RunDraws(run_generators(rng, self.num_runs), draws_per_step(rules.num_actions))
        self._place = PlacementCache(
            GridStack([s.grid for s in self.tiles], self.kernels), rules.dims
        )
        priorities = np.full(self.tilings, 1.0 / self.tilings)
        self.execution = StackExecution(self.tiles, priorities, self.kernels)

    @property
    def num_ids(self) -> int:
        return sum(s.num_ids for s in self.tiles)

    @property
    def grid(self):
        """Tiling 0's grid: the paper's N x N grid."""
        return self.tiles[0].grid

    @property
    def attention(self) -> None:
        return None

    @attention.setter
    def attention(self, value) -> None:
        if value is not None:
            raise ValueError("attention weights are not supported on tiled Shepherds")

    def field(self, obs) -> np.ndarray:
        """(E, obs) -> (E, A) the mean over the tilings of their Q-fields."""
        return self.field_at(self._place(obs))

    def field_at(self, placement: Placement) -> np.ndarray:
        """`field` of a Placement: one sum over the tilings' creeps of w / T x Q."""
        return self.execution.combined(placement)

    def act(self, obs) -> np.ndarray:
        return choose(self.field(obs), self.epsilon, self.draws.next())

    def learn(self, obs, actions, rewards, next_obs, valid=None, a_star=None) -> None:
        """Every tiling's Ids from (s, a, s'), each on its own cells (`Shepherd.learn`)."""
        before, after = self._place(obs), self._place(next_obs)
        self.execution.learn(before, after, actions, valid, self._a_star(after, a_star))

    def learn_at(self, before: Placement, actions, after: Placement, valid=None, a_star=None):
        """`learn` from the Placements of s and s'; a_star (target "combined") defaults to
        the greedy action of the mean field at s', ties to the lowest."""
        self.execution.learn(before, after, actions, valid, self._a_star(after, a_star))

    def _a_star(self, after: Placement, a_star):
        if self.target == "combined" and a_star is None:
            return self.field_at(after).argmax(axis=1)
        return a_star
