"""Decisions that end when the point changes cell: each run's decision held until the point
leaves the cell it was decided in (on the finest Shepherd's grid) or for `longest` steps,
and learned as one semi-MDP step, discounted by the time it took (Sutton, Precup & Singh
1999, options).

A fixed hold (`shepherd.agents.hold.HeldActions`) decides in lockstep every k steps: near
the goal a decision of k full-force steps changes the ball's speed by more than a velocity
bin, and the agent cannot act between decision points. Ending a decision when the state
changes puts the decision points where the Ids' state does change, and as often as the
point crosses cells: more often near the goal, where the fine cells are small and the
agent must brake.

A decision of tau steps is learned with the discount gamma^(tau / unit), so gamma stays
the discount of `unit` steps (a preset's hold) whatever the decision's length, and the
horizon in time is the preset's. Runs decide at their own steps: every step the inner agent
acts for every run (so a run takes one row of its own draws per step, whatever its batch
mates do), and a run takes the new action only when its decision ended; on a step where
no run decides, only the draws are taken, which is all the inner act would change. The learn step
groups the runs whose decisions ended by their length, one inner `learn` per length with
that length's discount.
"""

from __future__ import annotations

import math

import numpy as np

from shepherd.agents.base import Agent
from shepherd.agents.multi import MultiShepherd
from shepherd.agents.placement import as_view
from shepherd.agents.replay import obs_from_parts, obs_parts
from shepherd.agents.shepherd import Shepherd
from shepherd.agents.tiles import TiledShepherd, tiles_of
from shepherd.checks import positive_int


def finest_grid(agent):
    """The grid of the finest Shepherd of a Shepherd, TiledShepherd or MultiShepherd (its
    first tiling's)."""
    members = getattr(agent, "shepherds", None) or [agent]
    finest = max(members, key=lambda m: m.resolution)
    return tiles_of(finest)[0].grid


def learners(agent) -> list:
    """The Shepherds whose `gamma` the TD updates read: every tiling of every member."""
    members = getattr(agent, "shepherds", None) or [agent]
    return [tile for member in members for tile in tiles_of(member)] + list(
        getattr(agent, "silent", [])
    )


class CellDecisions(Agent):
    """`agent` (a Shepherd, TiledShepherd or MultiShepherd) deciding per run when the point
    leaves its decision's cell on `grid` (default: the finest Shepherd's), after at most
    `longest` steps, and learning each decision of tau steps with discount
    gamma^(tau / unit) (gamma: the Shepherds' own, read at construction).

    Args:
        agent: the inner agent; its Shepherds' gamma is per `unit` steps.
        longest: the most steps a decision lasts, >= 1.
        unit: the steps gamma discounts, >= 1 (a fixed-hold preset's hold).
        grid: the `shepherd.agents.grid.Grid` whose cells end decisions.
    """

    def __init__(self, agent: Agent, longest: int, unit: int, grid=None):
        self.agent = agent
        self.longest = positive_int("longest", longest)
        self.unit = positive_int("unit", unit)
        self.grid = finest_grid(agent) if grid is None else grid
        self.num_runs = agent.num_runs
        self._base_gamma = {id(s): s.gamma for s in learners(agent)}
        self._dims = self.grid.dims
        self._deciding = np.ones(self.num_runs, bool)
        self._age = np.zeros(self.num_runs, np.intp)
        self._actions = np.zeros(self.num_runs, np.intp)
        self._cell = np.zeros(self.num_runs, np.intp)
        self._valid = np.ones(self.num_runs, bool)
        self._reward = np.zeros(self.num_runs)
        self._start: dict[str, np.ndarray] | None = None
        self._kind = None
        self._lows, self._scales = self.grid.low.tolist(), self.grid._scale.tolist()
        self._one, self._none = np.ones(1, bool), np.zeros(1, bool)
        # agents whose act is the field's argmax with one row of draws and nothing else
        self._draws_only = type(agent) in (Shepherd, TiledShepherd, MultiShepherd)

    def __getattr__(self, name):  # kernels, q, shepherds, ...: the inner agent's
        return getattr(self.__dict__["agent"], name)

    def act(self, obs) -> np.ndarray:
        new = self._deciding
        quiet = not new[0] if self.num_runs == 1 else not new.any()
        if quiet and self._draws_only:
            # no run decides: take the step's row of draws the inner act would take (its
            # one side effect), not its field: the same bits at a fraction of the cost
            self.agent.draws.next()
            return self._actions.copy()
        fresh = self.agent.act(obs)  # every run, every step: its draws are its own
        if new.any():
            parts = obs_parts(obs, "")
            if self._start is None:
                self._kind = type(obs)
                self._start = {k: v.copy() for k, v in parts.items()}
            else:
                for key, value in parts.items():
                    self._start[key][new] = value[new]
            self._actions[new] = fresh[new]
            self._cell[new] = self.grid.cells(as_view(obs, self._dims).point)[new]
            self._deciding = np.zeros(self.num_runs, bool)
        return self._actions.copy()

    def _moved(self, next_obs) -> np.ndarray:
        """(E,) whether each run's point is out of its decision's cell; for one run on
        Python floats (the control loop: numpy's fixed cost per call is most of it), with
        `Grid.cells`'s arithmetic."""
        point = as_view(next_obs, self._dims).point
        if self.num_runs != 1:
            return self.grid.cells(point) != self._cell
        grid, cell = self.grid, 0
        for x, low, scale in zip(point[0].tolist(), self._lows, self._scales):
            cell = cell * grid.bins + min(max(math.floor((x - low) * scale), 0), grid.bins - 1)
        return self._one if cell != self._cell[0] else self._none

    def _goes_on(self, next_obs, rewards, valid) -> bool:
        """One run whose decision goes on (not moved, not at its longest, no restart),
        counted on Python numbers; False leaves the step to `learn`'s array path."""
        age = int(self._age[0]) + 1
        if age >= self.longest or (valid is not None and not valid[0]) or self._moved(next_obs)[0]:
            return False
        self._age[0] = age
        self._reward[0] += float(rewards[0])
        return True

    def learn(self, obs, actions, rewards, next_obs, valid=None) -> None:
        if self.num_runs == 1 and self._goes_on(next_obs, rewards, valid):
            return  # the control loop's usual step
        self._age += 1
        self._reward += rewards
        ended = self._moved(next_obs)
        ended = ended | (self._age >= self.longest)
        if valid is not None:  # a restart ends the decision, unlearned
            self._valid &= valid
            ended = ended | ~np.asarray(valid)
        if not ended.any():  # most steps: the decisions go on
            return
        learned = ended & self._valid
        if learned.any():
            start = obs_from_parts(self._kind, self._start, "")
            for tau in np.unique(self._age[learned]):
                self._learn_as(int(tau), start, next_obs, learned & (self._age == tau))
        self._deciding = ended
        self._age[ended] = 0
        self._reward[ended] = 0.0
        self._valid[ended] = True

    def _learn_as(self, tau: int, start, next_obs, runs: np.ndarray) -> None:
        """The decisions of `runs`, all of tau steps, learned with gamma^(tau / unit)."""
        shepherds = learners(self.agent)
        for shepherd in shepherds:  # one an agent event added since: its gamma as it came
            base = self._base_gamma.setdefault(id(shepherd), shepherd.gamma)
            shepherd.gamma = base if tau == self.unit else float(base ** (tau / self.unit))
        try:  # a fused stack re-reads only the gammas (`FusedStack._regamma`)
            self.agent.learn(start, self._actions, self._reward, next_obs, runs)
        finally:
            for shepherd in shepherds:
                shepherd.gamma = self._base_gamma[id(shepherd)]

    def observe(self, rewards, good, bad, reset) -> None:
        self.agent.observe(rewards, good, bad, reset)
