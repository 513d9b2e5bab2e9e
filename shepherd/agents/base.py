"""The one small interface every agent has, and the random draws and action selection they share."""

from __future__ import annotations

import numbers
from collections.abc import Sequence

import numpy as np

from shepherd.env.actions import NUM_ACTIONS


class Agent:
    """E independent runs acting and learning in lockstep.

    `act(obs)` takes (E, obs_dim) observations and returns (E,) actions; `learn(obs,
    actions, rewards, next_obs, valid)` takes one transition per run ((E,) arrays; `valid`
    masks the runs whose transition should be learned from, e.g. False where the board was
    re-dealt). Agents never touch files or the global RNG: each run has its own generator,
    so a run's result does not depend on which batch it is stepped in.
    """

    num_runs: int

    def act(self, obs: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def learn(
        self,
        obs: np.ndarray,
        actions: np.ndarray,
        rewards: np.ndarray,
        next_obs: np.ndarray,
        valid: np.ndarray | None = None,
    ) -> None:
        """Learn from one transition per run (a no-op for fixed policies)."""

    def observe(self, rewards, good, bad, reset) -> None:
        """What the step just played paid and reached, per run ((E,) each: reward, good and
        bad goals reached, whether the world was reset): for agents that learn from the
        outcome of reaching a goal (`shepherd.lifelong.weights`); a no-op for others."""


def agent_seed_sequence(seed: int) -> np.random.SeedSequence:
    """The agent's stream of run `seed` (the game uses the seed itself, as PLE's rng=)."""
    return np.random.SeedSequence(seed).spawn(1)[0]


def run_generators(rng, num_runs: int) -> list[np.random.Generator]:
    """One generator per run from: a list of E generators, one generator (E children are
    spawned from it), an int seed or a SeedSequence (likewise), or None (fresh entropy)."""
    if isinstance(rng, Sequence) and not isinstance(rng, (str, bytes)):
        if len(rng) != num_runs:
            raise ValueError(
                f"rng must give one generator per run: got {len(rng)} for {num_runs} runs"
            )
        return list(rng)
    if isinstance(rng, np.random.Generator):
        return rng.spawn(num_runs)
    if rng is None or isinstance(rng, (numbers.Integral, np.random.SeedSequence)):
        seq = rng if isinstance(rng, np.random.SeedSequence) else np.random.SeedSequence(rng)
        return [np.random.default_rng(child) for child in seq.spawn(num_runs)]
    raise ValueError(f"rng must be a Generator, a list of them, an int seed or None, got {rng!r}")


class RunDraws:
    """Uniform draws for E runs, `width` per run and step, taken in blocks per run.

    Every step takes one row from each run's own generator, whatever the agent does with
    it, so run e's stream (and its actions) is the same alone or in any batch.

    Args:
        rngs: E generators.
        width: uniforms per run and step.
        block: steps drawn at a time.
    """

    def __init__(self, rngs: list[np.random.Generator], width: int, block: int = 512):
        self.rngs, self.width, self.block = rngs, width, block
        self._rows = np.empty((len(rngs), 0, width))
        self._at = 0

    def next(self) -> np.ndarray:
        """(E, width) uniforms in [0, 1) for this step."""
        if self._at == self._rows.shape[1]:
            self._rows = np.stack([g.random((self.block, self.width)) for g in self.rngs])
            self._at = 0
        self._at += 1
        return self._rows[:, self._at - 1]


def argmax_random(values: np.ndarray, u: np.ndarray, candidates=None) -> np.ndarray:
    """(E, A) values -> (E,) argmax per row, ties broken uniformly by the draws u (E, A).

    Args:
        candidates: optional (E, A) bool; only these actions may be chosen.
    """
    if candidates is not None:
        values = np.where(candidates, values, -np.inf)
    best = values == values.max(axis=1, keepdims=True)
    # a draw per tied action, 0 elsewhere: the largest is a uniform pick among the ties
    return (u * best).argmax(axis=1)


def epsilon_greedy(
    greedy: np.ndarray, epsilon: float, u: np.ndarray, num_actions: int = NUM_ACTIONS
) -> np.ndarray:
    """Replace run e's greedy action by a uniform one where u[e, 0] < epsilon, the action
    being floor(u[e, 1] * A), A = num_actions (PLE's 5 by default)."""
    explore = u[:, 0] < epsilon
    if not explore.any():
        return greedy
    return np.where(explore, (u[:, 1] * num_actions).astype(greedy.dtype), greedy)


def draws_per_step(num_actions: int) -> int:
    """Uniforms an epsilon-greedy agent takes per run and step: A for tie-breaks, 2 to
    explore (A = `Rules.num_actions`, 2D + 1)."""
    return num_actions + 2


#: `draws_per_step` of PLE's five actions (D = 2).
DRAWS_PER_STEP = draws_per_step(NUM_ACTIONS)


def choose(values: np.ndarray, epsilon: float, u: np.ndarray, candidates=None) -> np.ndarray:
    """Epsilon-greedy argmax of (E, A) values with the step's (E, A + 2) draws."""
    a = values.shape[1]
    if len(values) == 1 and candidates is None:  # one run, a control loop: plain Python
        return np.array([_choose_one(values[0].tolist(), epsilon, u[0].tolist(), a)], np.intp)
    greedy = argmax_random(values, u[:, :a], candidates)
    return epsilon_greedy(greedy, epsilon, u[:, a:], a)


def _choose_one(values: list, epsilon: float, u: list, num_actions: int) -> int:
    """`choose` for one run on Python floats: the same comparisons and products as
    `argmax_random` and `epsilon_greedy`, without their eight numpy calls."""
    if u[num_actions] < epsilon:
        return int(u[num_actions + 1] * num_actions)
    best = max(values)
    picks = [draw * (1.0 if value == best else 0.0) for draw, value in zip(u, values)]
    return picks.index(max(picks))
