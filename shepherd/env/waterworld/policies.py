"""Reference policies for WaterWorld, batched over boards: uniform random and greedy-velocity."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from shepherd.env.actions import NUM_ACTIONS, THRUST
from shepherd.env.waterworld.board import Boards


def random_actions(
    rng: np.random.Generator | np.random.RandomState,
    num_boards: int,
    num_actions: int = NUM_ACTIONS,
) -> np.ndarray:
    """(E,) uniform actions in 0..A-1 (PLE's 0..4 by default) drawn from `rng` (a Generator
    or a RandomState)."""
    if isinstance(rng, np.random.RandomState):
        return rng.randint(0, num_actions, size=num_boards)
    return rng.integers(0, num_actions, size=num_boards)


def greedy_velocity(
    pos: np.ndarray,
    vel: np.ndarray,
    good: np.ndarray,
    cpos: np.ndarray,
    speed: float,
    gain: float = 5.0,
    thrust: np.ndarray = THRUST,
) -> np.ndarray:
    """Chase the nearest green creep: the thrust whose next velocity is closest to gain x offset.

    The hand-coded controller of the real-PLE measurements (docs/waterworld.md; k = 5 was
    about best there). It reads
    the game state and never avoids red creeps. Every sum runs over the D axes, so it
    plays any number of axes given that game's thrust table.

    Args:
        pos, vel: (E, D) player position and velocity.
        good: (E, C) bool creep types; cpos: (E, C, D) creep centres.
        speed: the thrust impulse, 0.25 * width.
        gain: k, the desired velocity per pixel of offset.
        thrust: (A, D) unit thrust per action (`Rules.thrust`; PLE's D = 2 table by
            default), noop last.

    Returns:
        (E,) actions; NOOP on a board without a green creep. Ties go to the lower index.
    """
    dist2 = ((cpos - pos[:, None, :]) ** 2).sum(axis=2)
    dist2 = np.where(good, dist2, np.inf)
    nearest = dist2.argmin(axis=1)
    target = cpos[np.arange(len(pos)), nearest]
    desired = gain * (target - pos)
    candidates = vel[:, None, :] + thrust[None] * speed
    miss = ((candidates - desired[:, None, :]) ** 2).sum(axis=2)
    actions = miss.argmin(axis=1)
    return np.where(good.any(axis=1), actions, len(thrust) - 1)


@dataclass
class Totals:
    """Per-board sums over a run: reward, green and red catches, game overs; all (E,)."""

    reward: np.ndarray
    green: np.ndarray
    red: np.ndarray
    game_overs: np.ndarray


def play(boards: Boards, policy: str, steps: int, action_seeds=None) -> Totals:
    """Play `steps` lockstep steps of continuous WaterWorld with a reference policy.

    Args:
        boards: dealt, continuous `Boards`.
        policy: "random" or "greedy_velocity".
        steps: T.
        action_seeds: for "random", one seed per board; board b's actions are
            `RandomState(action_seeds[b]).randint(0, A)` per step (A = 5 for D = 2), the
            protocol of the PLE measurements (docs/waterworld.md: seeds 10000 + env seed).

    Returns:
        the run's totals per board.
    """
    e, rules = boards.num_boards, boards.rules
    totals = Totals(*(np.zeros(e) for _ in range(4)))
    if policy == "random":
        seeds = range(e) if action_seeds is None else action_seeds
        actions = np.stack(
            [np.random.RandomState(s).randint(0, rules.num_actions, size=steps) for s in seeds],
            axis=1,
        )  # (T, E)
    elif policy != "greedy_velocity":
        raise ValueError(f"policy must be 'random' or 'greedy_velocity', got {policy!r}")
    speed, thrust = rules.speed, rules.thrust
    for t in range(steps):
        if policy == "random":
            a = actions[t]
        else:
            a = greedy_velocity(
                boards.pos, boards.vel, boards.good, boards.cpos, speed, thrust=thrust
            )
        result = boards.step(a)
        totals.reward += result.reward
        totals.green += result.green
        totals.red += result.red
        totals.game_overs += result.game_over
    return totals
