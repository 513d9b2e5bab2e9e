"""The observation layout shared by the single, batched and PLE-backed WaterWorld envs.

For D axes (docs/dimensions.md) an observation is [pos (D), vel (D), (is_good, centre (D))
x C]: [x, y, vx, vy, (is_good, x, y) x C] in PLE's D = 2 game.
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

from shepherd.env.view import WorldView
from shepherd.env.waterworld.rules import Rules

PLAYER_FIELDS = ("x", "y", "vx", "vy")  # D = 2
CREEP_FIELDS = ("is_good", "x", "y")  # D = 2


def observation_size(num_creeps: int, dims: int = 2) -> int:
    """2D player values, then 1 + D per creep (4 + 3C for D = 2)."""
    return 2 * dims + (1 + dims) * num_creeps


def observation_space(rules: Rules) -> spaces.Box:
    """The float64 Box of `[x, y, vx, vy, (is_good, x, y) x C]` (see `WaterWorld`'s table),
    or its D-axis form.

    Bounds follow from the rules, per axis: the player stays in [0, size - 2r] (and starts
    at the centre); a velocity component v_n = 0.975 (v_{n-1} + s) stays under 39 s, s
    being the thrust 0.25 W; creep centres stay in [r, size - r] once they have moved, and
    spawn in [1.5r, H - 1.5r] on every axis (PLE uses the height for x too).
    """
    r, d = rules.radius, rules.dims
    spawn_lo, spawn_hi = rules.spawn_range
    v_max = 39.0 * rules.speed
    player_lo = [0.0] * d + [-v_max] * d
    player_hi = [max(top, start) for top, start in zip(rules.player_max, rules.start)]
    player_hi += [v_max] * d
    creep_lo = [0.0] + [min(r, spawn_lo)] * d
    creep_hi = [1.0] + [max(n - r, spawn_hi) for n in rules.size]
    low = np.array(player_lo + creep_lo * rules.num_creeps, np.float64)
    high = np.array(player_hi + creep_hi * rules.num_creeps, np.float64)
    return spaces.Box(low=low, high=high, dtype=np.float64)


def split_observation(obs: np.ndarray, dims: int = 2) -> tuple[np.ndarray, np.ndarray]:
    """(E, 2D + (1 + D)C) observations -> player (E, 2D) [pos, vel] and creeps (E, C, 1 + D)
    [is_good, centre] (views); for D = 2, (E, 4) [x, y, vx, vy] and (E, C, 3)."""
    player = obs[..., : 2 * dims]
    creeps = obs[..., 2 * dims :].reshape(*obs.shape[:-1], -1, 1 + dims)
    return player, creeps


def waterworld_view(obs: np.ndarray, dims: int = 2) -> WorldView:
    """(E, 2D + (1 + D)C) observations, or one (2D + (1 + D)C,), -> the `WorldView` agents
    read: the player as the point, the creeps' centres as the C goals, green ones good.
    Its arrays are views into obs, but `good` (is_good nonzero: a small bool array)."""
    obs = obs if obs.ndim == 2 else obs[None]
    # split_observation's views, inlined: an agent builds a view per observation, and each
    # numpy call here costs ~0.5 us of a ~50 us step
    creeps = obs[:, 2 * dims :].reshape(len(obs), -1, 1 + dims)
    point, velocity = obs[:, :dims], obs[:, dims : 2 * dims]
    # is_good is 0.0 or 1.0 (the envs write booleans), so nonzero is what > 0.5 would say,
    # at a third of a comparison's cost
    return WorldView(point, velocity, creeps[:, :, 1:], creeps[:, :, 0].astype(bool))
