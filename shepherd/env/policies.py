"""Reference policies for WaterWorld, batched over boards: uniform random and greedy-velocity."""

from __future__ import annotations

import numpy as np

from shepherd.env.rules import NUM_ACTIONS, THRUST


def random_actions(rng: np.random.Generator | np.random.RandomState, num_boards: int) -> np.ndarray:
    """(E,) uniform actions in 0..4 drawn from `rng` (a Generator or a RandomState)."""
    if isinstance(rng, np.random.RandomState):
        return rng.randint(0, NUM_ACTIONS, size=num_boards)
    return rng.integers(0, NUM_ACTIONS, size=num_boards)


def greedy_velocity(
    pos: np.ndarray, vel: np.ndarray, good: np.ndarray, cpos: np.ndarray,
    speed: float, gain: float = 5.0,
) -> np.ndarray:
    """Chase the nearest green creep: the thrust whose next velocity is closest to gain x offset.

    The hand-coded controller of FACTS.md section 13 (k = 5 was about best there). It reads
    the game state and never avoids red creeps.

    Args:
        pos, vel: (E, 2) player position and velocity.
        good: (E, C) bool creep types; cpos: (E, C, 2) creep centres.
        speed: the thrust impulse, 0.25 * width.
        gain: k, the desired velocity per pixel of offset.

    Returns:
        (E,) actions; NOOP on a board without a green creep. Ties go to the lower index.
    """
    dist2 = ((cpos - pos[:, None, :]) ** 2).sum(axis=2)
    dist2 = np.where(good, dist2, np.inf)
    nearest = dist2.argmin(axis=1)
    target = cpos[np.arange(len(pos)), nearest]
    desired = gain * (target - pos)
    candidates = vel[:, None, :] + THRUST[None] * speed
    miss = ((candidates - desired[:, None, :]) ** 2).sum(axis=2)
    actions = miss.argmin(axis=1)
    return np.where(good.any(axis=1), actions, NUM_ACTIONS - 1)
