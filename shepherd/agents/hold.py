"""Decisions every k steps: an agent's action held for k env steps, learned as one step.

A physics simulation steps finely (PointMaze: 0.01 s, a ball at 1 m/s crosses a 0.33 m
cell in 33 steps), so on one step a Shepherd's state rarely changes and its Ids' values
decay by gamma per step across a cell: the field between actions differs by little more
than rounding. Holding each decision for k steps, and learning from (s_t, a, s_{t+k}), puts
the Ids on the time scale of their grid, as frame skipping does for Atari agents. Every
env step is still played and recorded.
"""

from __future__ import annotations

import numpy as np

from shepherd.agents.base import Agent
from shepherd.checks import positive_int


class HeldActions(Agent):
    """`agent` deciding every `hold` steps and learning from each decision's outcome.

    The runs decide in lockstep (steps 0, k, 2k, ...). The transition learned is the one
    from the observation of the decision to the observation k steps later, valid only if
    no run restarted in between (an episode restart is not the action's consequence); the
    reward passed on is the sum over the k steps (the Ids do not read it).

    Args:
        agent: any `Agent`.
        hold: k >= 1 (1: the agent as it is).
    """

    def __init__(self, agent: Agent, hold: int):
        self.agent, self.hold = agent, positive_int("hold", hold)
        self.num_runs = agent.num_runs
        self._age = 0  # steps since the decision
        self._start = self._actions = None
        self._reward = np.zeros(self.num_runs)
        self._valid = np.ones(self.num_runs, bool)

    def __getattr__(self, name):  # kernels, q, ...: the inner agent's
        return getattr(self.__dict__["agent"], name)

    def act(self, obs) -> np.ndarray:
        if self._age == 0:
            self._start, self._actions = obs.copy(), self.agent.act(obs)  # own the obs
        return self._actions

    def learn(self, obs, actions, rewards, next_obs, valid=None) -> None:
        self._reward += rewards
        if valid is not None:
            self._valid &= valid
        self._age += 1
        if self._age == self.hold:
            self.agent.learn(self._start, self._actions, self._reward, next_obs, self._valid)
            self._age = 0
            self._reward = np.zeros(self.num_runs)
            self._valid = np.ones(self.num_runs, bool)

    def observe(self, rewards, good, bad, reset) -> None:
        self.agent.observe(rewards, good, bad, reset)  # every step: outcomes are not held
