"""The observation layout shared by the single, batched and PLE-backed WaterWorld envs."""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

from shepherd.env.rules import NUM_ACTIONS, Rules

PLAYER_FIELDS = ("x", "y", "vx", "vy")
CREEP_FIELDS = ("is_good", "x", "y")


def observation_size(num_creeps: int) -> int:
    """4 player values, then 3 per creep."""
    return len(PLAYER_FIELDS) + len(CREEP_FIELDS) * num_creeps


def observation_space(rules: Rules) -> spaces.Box:
    """The float64 Box of `[x, y, vx, vy, (is_good, x, y) x C]` (see `WaterWorld`'s table).

    Bounds follow from the rules: the player stays in [0, W - 2r] x [0, H - 2r] (and starts
    at the centre); a velocity component v_n = 0.975 (v_{n-1} + s) stays under 39 s, s being
    the thrust 0.25 W; creep centres stay in [r, W - r] x [r, H - r] once they have moved,
    and spawn in [1.5r, H - 1.5r] on both axes (PLE uses the height for x too).
    """
    r = rules.radius
    spawn_lo, spawn_hi = rules.spawn_range
    start_x, start_y = rules.start
    top_x, top_y = rules.player_max
    v_max = 39.0 * rules.speed
    player_lo = [0.0, 0.0, -v_max, -v_max]
    player_hi = [max(top_x, start_x), max(top_y, start_y), v_max, v_max]
    creep_lo = [0.0, min(r, spawn_lo), min(r, spawn_lo)]
    creep_hi = [1.0, max(rules.width - r, spawn_hi), max(rules.height - r, spawn_hi)]
    low = np.array(player_lo + creep_lo * rules.num_creeps, np.float64)
    high = np.array(player_hi + creep_hi * rules.num_creeps, np.float64)
    return spaces.Box(low=low, high=high, dtype=np.float64)


def action_space() -> spaces.Discrete:
    """PLE's five actions: 0 up, 1 left, 2 right, 3 down, 4 noop."""
    return spaces.Discrete(NUM_ACTIONS)


def split_observation(obs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(E, 4 + 3C) observations -> player (E, 4) [x, y, vx, vy] and creeps (E, C, 3)
    [is_good, x, y] (views)."""
    player = obs[..., : len(PLAYER_FIELDS)]
    creeps = obs[..., len(PLAYER_FIELDS):].reshape(*obs.shape[:-1], -1, len(CREEP_FIELDS))
    return player, creeps
