"""What to listen to, learned: the weight of each goal kind from the rewards received on
reaching a goal of that kind, so that an agent notices by itself that the task changed
(green and red swapping meaning, docs/lifelong.md).

The estimator, per run and goal kind k (WaterWorld's two: shown green, shown red): m_k is
a running mean of the reward per goal reached, m_k <- m_k + rate (r / n_k - m_k), updated
on the steps where goals of kind k alone were reached (n_k of them, paying r in all) and
the world was not reset (the win bonus comes with a re-deal: not a creep's value). It
starts at the given weights' values, +1 green and -1 red (PLE's rewards), so until a goal
pays otherwise the learned agent is the given one to the bit.

The agent then reads each goal by what its kind is learned to be worth: a goal of a kind
with m_k > 0 is good (pulls, with green_weight), one with m_k <= 0 bad (pushes, with the
red weights). It learns the sign of W per kind; the magnitudes stay the configured pull
and push. The inner agent sees the goals relabelled: its Ids, tables and compiled paths
are untouched.
"""

from __future__ import annotations

import numpy as np

from shepherd.agents.base import Agent
from shepherd.checks import share
from shepherd.env.view import WorldView

#: The given weights' values of WaterWorld's kinds, [green, red]: the estimates' start.
GIVEN = (1.0, -1.0)


def relabels(learned: bool, events) -> bool:
    """Whether a composition reads goals through GoalKindWeights: its weights are
    `learned`, or one of its agent events (`events`) tells it of a swap."""
    return learned or any(e.what == "swap" for e in events)


class GoalKindWeights(Agent):
    """`agent` reading each goal as good or bad by its kind's weight: learned (`learned`)
    or given, with the colours possibly swapped by being told (`tell_swap`).

    Args:
        agent: the Shepherd or Multi-Shepherd (any agent reading WaterWorld observations
            or WorldViews).
        dims: the game's axes (to find the flags in WaterWorld's flat observations).
        learned: update the estimates from `observe`; False keeps the given weights.
        rate: the estimator's step size in (0, 1].
    """

    def __init__(self, agent: Agent, dims: int, learned: bool = True, rate: float = 0.5):
        self.agent, self.dims, self.learned = agent, dims, bool(learned)
        self.rate = share("weight_rate", rate)
        self.num_runs = agent.num_runs
        self.estimates = np.tile(np.array(GIVEN), (self.num_runs, 1))  # (E, 2) [green, red]
        self.told_swap = False

    def __getattr__(self, name):  # kernels, shepherds, q, ...: the inner agent's
        return getattr(self.__dict__["agent"], name)

    def tell_swap(self) -> None:
        """The agent is told green and red swapped meaning: the kinds' weights swap."""
        self.estimates = self.estimates[:, ::-1].copy()
        self.told_swap = not self.told_swap

    def reads_good(self) -> np.ndarray:
        """(E, 2) whether a goal shown green, shown red, is read as good."""
        return self.estimates > 0

    def act(self, obs) -> np.ndarray:
        return self.agent.act(self._relabel(obs))

    def learn(self, obs, actions, rewards, next_obs, valid=None) -> None:
        self.agent.learn(self._relabel(obs), actions, rewards, self._relabel(next_obs), valid)

    def observe(self, rewards, good, bad, reset) -> None:
        self.agent.observe(rewards, good, bad, reset)
        if not self.learned:
            return
        good, bad = np.asarray(good), np.asarray(bad)
        clean = ~np.asarray(reset, bool)
        rewards = np.asarray(rewards, np.float64)
        for kind, (mine, other) in enumerate(((good, bad), (bad, good))):
            runs = np.flatnonzero(clean & (mine > 0) & (other == 0))
            if runs.size:
                sample = rewards[runs] / mine[runs]
                m = self.estimates[runs, kind]
                self.estimates[runs, kind] = m + self.rate * (sample - m)

    def _relabel(self, obs):
        """The observation with each goal's flag its kind's reading; as it is (the same
        object) while every run reads green good and red bad."""
        reads = self.reads_good()
        if reads[:, 0].all() and not reads[:, 1].any():
            return obs
        if isinstance(obs, WorldView):
            good = np.where(obs.good, reads[:, :1], reads[:, 1:])
            return WorldView(obs.point, obs.velocity, obs.goals, good)
        obs = np.array(obs, ndmin=2)
        flags = obs[:, 2 * self.dims :: 1 + self.dims]
        flags[...] = np.where(flags > 0, reads[:, :1], reads[:, 1:])
        return obs
