"""The deep baselines' egocentric observation of WaterWorld (agent.observation): the player
at the centre of its world, the creeps nearest first, every value of order one.

The raw observation (`shepherd.env.waterworld.spaces`) gives absolute pixels with the creeps in the
game's slot order, so a net has to learn a subtraction and a sort before it can aim; the
encoding practitioners build for such games does both for it. For D axes (D = 2 in PLE's
game) and C creeps, `egocentric` is

    [player offset from the board's centre / size (D), player velocity / W px/s (D),
     (kind, creep centre - player / size (D)) x C nearest first]      4 + 3C for D = 2

with kind +1 for a green creep and -1 for a red one, and `egocentric_velocity` adds each
creep's velocity / the creeps' top speed (D) after its offset: 4 + 5C for D = 2.

- Sizes are per axis (width, height, depth), so every offset is in (-1, 1). The player's
  own position is kept (as an offset from the centre, in [-0.5, 0.5]): it is what tells
  a net where the walls are, which stop the player dead.
- Velocities: the player's over W px/s, one board width per second (4 x the thrust of
  one action; 99% of steps stay under 1.5 under random or greedy play, the terminal speed
  is 9.75); a creep's over its top speed 0.25 W, so in [-1, 1].
- Nearest first by Euclidean distance in pixels, ties in slot order (a stable sort).
- A creep's velocity is not in the game's observation; it is estimated as its
  displacement since the last step over dt, `creep_velocities` matching each creep to its
  previous self by the game's order rule (caught creeps leave their slot, replacements
  join at the end). A creep new this step, and every creep after a re-deal, has velocity 0.

These are fixed scales, so the deep runs on them take no VecNormalize
(`shepherd.agents.deep.run_one`).
"""

from __future__ import annotations

import gymnasium
import numpy as np
from gymnasium import spaces

from shepherd.env.view import WorldView
from shepherd.env.waterworld.rules import Rules
from shepherd.env.waterworld.spaces import waterworld_view

#: agent.observation's values; raw is the game's own observation (and the default).
OBSERVATIONS = ("raw", "egocentric", "egocentric_velocity")
#: The player's velocity scale in units of the thrust (0.25 W px/s): W px/s.
PLAYER_VELOCITY_THRUSTS = 4.0


def features_per_creep(dims: int, velocity: bool) -> int:
    """1 + D (kind, offset), or 1 + 2D with the creep's velocity."""
    return 1 + dims * (2 if velocity else 1)


def egocentric(
    view: WorldView, rules: Rules, creep_velocity: np.ndarray | None = None
) -> np.ndarray:
    """E runs' views -> (E, 2D + (1 + D)C) egocentric observations, float32; with
    `creep_velocity` (E, C, D) px/s in the view's slot order, (E, 2D + (1 + 2D)C)."""
    size = np.asarray(rules.size, np.float64)  # (D,)
    offsets = view.goals - view.point[:, None]  # (E, C, D) px
    order = np.argsort((offsets**2).sum(axis=2), axis=1, kind="stable")  # (E, C)
    take = lambda a: np.take_along_axis(a, order[..., None], axis=1)  # noqa: E731
    kind = np.where(view.good, 1.0, -1.0)[..., None]  # (E, C, 1)
    creeps = [take(kind), take(offsets) / size]
    if creep_velocity is not None:
        creeps.append(np.clip(take(creep_velocity) / rules.speed, -1.0, 1.0))
    player = [
        (view.point - 0.5 * size) / size,
        view.velocity / (PLAYER_VELOCITY_THRUSTS * rules.speed),
    ]
    e = view.num_runs
    parts = player + [np.concatenate(creeps, axis=2).reshape(e, -1)]
    return np.concatenate(parts, axis=1).astype(np.float32)


def egocentric_space(rules: Rules, velocity: bool) -> spaces.Box:
    """The float32 Box of `egocentric`'s observations of a game of these rules."""
    d, c = rules.dims, rules.num_creeps
    v_max = 39.0 / PLAYER_VELOCITY_THRUSTS  # the player's terminal speed, 39 thrusts
    creep = [1.0] * (1 + d) + ([1.0] * d if velocity else [])
    high = np.array([0.5] * d + [v_max] * d + creep * c, np.float32)
    return spaces.Box(low=-high, high=high, dtype=np.float32)


def creep_velocities(before: np.ndarray, after: np.ndarray, rules: Rules) -> np.ndarray:
    """One board's creeps (C, 1 + D) [is_good, centre] on two consecutive steps -> (C, D)
    the velocities (px/s) of `after`'s creeps, 0 for a creep new on that step.

    The game keeps its creeps in insertion order: a caught creep leaves the list and its
    replacement joins the end, so the creeps that survived a step are a subsequence of
    those before it. Each creep of `after` in turn is matched to the next creep of
    `before` of its kind that is within one step's move (the top speed x dt on every
    axis); one that matches none is new, and so are those after it."""
    reach = rules.speed * rules.dt * (1 + 1e-9) + 1e-9  # a move, with rounding room
    velocity = np.zeros((len(after), rules.dims))
    j = 0
    for i, creep in enumerate(after):
        while j < len(before):
            old = before[j]
            j += 1
            if old[0] == creep[0] and np.all(np.abs(creep[1:] - old[1:]) <= reach):
                velocity[i] = (creep[1:] - old[1:]) / rules.dt
                break
    return velocity


class EgocentricObservation(gymnasium.ObservationWrapper):
    """One WaterWorld env (or a wrapper of one: a Recorder, task events) seen egocentrically
    (`egocentric`); with `velocity`, with the creeps' estimated velocities. A step whose
    info says `redealt` starts the velocity estimate afresh (the board is new)."""

    def __init__(self, env: gymnasium.Env, rules: Rules, velocity: bool = False):
        super().__init__(env)
        self.rules, self.velocity = rules, velocity
        self.observation_space = egocentric_space(rules, velocity)
        self._before = None  # the last step's creeps (C, 1 + D), for the velocity estimate
        self._redealt = True

    def reset(self, *, seed=None, options=None):
        self._redealt = True
        return super().reset(seed=seed, options=options)

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        self._redealt = bool(info.get("redealt", False))
        return self.observation(obs), reward, terminated, truncated, info

    def observation(self, obs):
        view = waterworld_view(np.asarray(obs, np.float64), self.rules.dims)
        if not self.velocity:
            return egocentric(view, self.rules)[0]
        d = self.rules.dims
        creeps = np.asarray(obs, np.float64)[2 * d :].reshape(-1, 1 + d)
        if self._redealt or self._before is None:
            estimate = np.zeros((len(creeps), d))
        else:
            estimate = creep_velocities(self._before, creeps, self.rules)
        self._before = creeps.copy()
        return egocentric(view, self.rules, estimate[None])[0]
