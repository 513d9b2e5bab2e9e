"""Experience replay for tabular learners: after each transition, `replay` past ones again.

Every Id learns from every transition, so a transition replayed teaches every goal once
more: on a goal task, where a decision's value must travel back along a path of tens of
decisions, one-step Q-learning moves it one decision per visit, and replaying the run's
past transitions (Lin 1992; Dyna-Q without a model) moves it as far on a fraction of the
env's steps. The transitions are stored as the agent saw them (WaterWorld's observation
rows or a `WorldView`) and learned through the agent's own `learn`, so every kernel and
table layout replays exactly as it learns.

Each run draws the decisions it replays from its own stream (`replay_seed_sequence`), one
uniform per replayed transition, whatever the other runs of its batch do: a run replays
the same transitions alone or in any batch. A draw that lands on a transition its run did
not learn from (an episode restart) replays nothing for that run.
"""

from __future__ import annotations

from dataclasses import fields, is_dataclass

import numpy as np

from shepherd.agents.base import Agent, RunDraws
from shepherd.checks import positive_int


def replay_seed_sequence(seed: int) -> np.random.SeedSequence:
    """Run `seed`'s replay stream: a sibling of the agent's (`agent_seed_sequence`, the
    first child), so adding replay leaves every action draw as it was."""
    return np.random.SeedSequence(seed).spawn(2)[1]


class ReplayBuffer:
    """Every transition of E lockstep runs, time-major: (T, E, ...) arrays per part of an
    observation, grown by doubling; `valid` (T, E) says which runs learned from each."""

    def __init__(self):
        self.count = 0
        self._parts: dict[str, np.ndarray] = {}
        self._valid: np.ndarray | None = None
        self._actions: np.ndarray | None = None
        self._kind = None

    def add(self, obs, actions, next_obs, valid) -> None:
        parts = {**obs_parts(obs, "s_"), **obs_parts(next_obs, "t_")}
        if self._kind is None:
            self._kind = type(obs)
        if self._valid is None or self.count == len(self._valid):
            self._grow(parts, len(actions))
        for key, value in parts.items():
            self._parts[key][self.count] = value
        self._actions[self.count] = actions
        self._valid[self.count] = True if valid is None else valid
        self.count += 1

    def _grow(self, parts: dict, runs: int) -> None:
        size = max(256, 2 * self.count)

        def grown(old, shape, dtype):
            new = np.zeros((size, *shape), dtype)
            if old is not None:
                new[: self.count] = old[: self.count]
            return new

        for key, value in parts.items():
            self._parts[key] = grown(self._parts.get(key), value.shape, value.dtype)
        self._actions = grown(self._actions, (runs,), np.intp)
        self._valid = grown(self._valid, (runs,), bool)

    def sample(self, times: np.ndarray):
        """The transitions at times (E,), one per run: (obs, actions, next_obs, valid)."""
        runs = np.arange(len(times))
        picked = {k: v[times, runs] for k, v in self._parts.items()}
        obs = obs_from_parts(self._kind, picked, "s_")
        next_obs = obs_from_parts(self._kind, picked, "t_")
        return obs, self._actions[times, runs], next_obs, self._valid[times, runs]


def obs_parts(obs, prefix: str) -> dict[str, np.ndarray]:
    """An observation's arrays by name: a dataclass's (a WorldView's) fields, or the array."""
    if is_dataclass(obs):
        return {prefix + f.name: np.asarray(getattr(obs, f.name)) for f in fields(obs)}
    return {prefix + "obs": np.asarray(obs)}


def obs_from_parts(kind, parts: dict, prefix: str):
    if kind is np.ndarray:
        return parts[prefix + "obs"]
    return kind(**{f.name: parts[prefix + f.name] for f in fields(kind)})


class ReplayedAgent(Agent):
    """`agent` learning, after each transition, from `replay` of its runs' past transitions
    drawn uniformly (each run from its own generator), through the agent's own `learn`.

    Args:
        agent: a one-step learner (n-step Shepherds learn from a ring of consecutive
            steps, which a replayed transition is not; the config refuses them).
        replay: transitions replayed per transition learned, >= 1.
        rngs: E generators, the runs' replay streams (`replay_seed_sequence`).
    """

    def __init__(self, agent: Agent, replay: int, rngs: list[np.random.Generator]):
        self.agent, self.replay = agent, positive_int("replay", replay)
        self.num_runs = agent.num_runs
        if len(rngs) != self.num_runs:
            raise ValueError(f"replay needs one generator per run: {len(rngs)} for {self.num_runs}")
        self.draws = RunDraws(list(rngs), self.replay)
        self.buffer = ReplayBuffer()
        self._zeros = np.zeros(self.num_runs)

    def __getattr__(self, name):  # kernels, q, shepherds, ...: the inner agent's
        return getattr(self.__dict__["agent"], name)

    def act(self, obs) -> np.ndarray:
        return self.agent.act(obs)

    def learn(self, obs, actions, rewards, next_obs, valid=None) -> None:
        self.agent.learn(obs, actions, rewards, next_obs, valid)
        self.buffer.add(obs, np.asarray(actions, np.intp), next_obs, valid)
        u = self.draws.next()  # (E, replay): every run draws, whatever it replays
        times = np.minimum((u * self.buffer.count).astype(np.intp), self.buffer.count - 1)
        for r in range(self.replay):
            before, acted, after, learned = self.buffer.sample(times[:, r])
            self.agent.learn(before, acted, self._zeros, after, learned)

    def observe(self, rewards, good, bad, reset) -> None:
        self.agent.observe(rewards, good, bad, reset)
