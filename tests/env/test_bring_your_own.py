"""docs/own-env.md, "Bring your own environment", as a user writes it: a Gymnasium env of
their own (here a tiny room with a point-mass, its observation laid out its own way) played
by Shepherds through GoalVectorEnv, a PointArena and a view_of."""

import gymnasium
import numpy as np
import pytest
from gymnasium import spaces

from shepherd.agents.baselines import RandomAgent
from shepherd.agents.shepherd import Shepherd
from shepherd.env.goal import GoalVectorEnv, PointArena
from shepherd.harness.runner import run_batch


class Room(gymnasium.Env):
    """A 4 m x 2 m room, its origin at a corner; state [vx, vy, x, y], a target to reach."""

    def __init__(self):
        self.observation_space = spaces.Dict(
            {
                "state": spaces.Box(-np.inf, np.inf, (4,)),
                "target": spaces.Box(0, 4, (2,)),
            }
        )
        self.action_space = spaces.Box(-1, 1, (2,))
        self.size = np.array([4.0, 2.0])

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.x, self.v = self.np_random.uniform(0, self.size), np.zeros(2)
        self.target = self.np_random.uniform(0, self.size)
        return self._obs(), {"success": False}

    def step(self, action):
        self.v = np.clip(0.9 * self.v + 0.05 * np.asarray(action), -0.3, 0.3)
        self.x = np.clip(self.x + self.v, 0, self.size)
        success = bool(np.linalg.norm(self.x - self.target) < 0.3)
        if success:  # a new target once this one is reached: one long life
            self.target = self.np_random.uniform(0, self.size)
        return self._obs(), float(success), False, False, {"success": success}

    def _obs(self):
        return {"state": np.concatenate([self.v, self.x]), "target": self.target.copy()}


def view_of(obs):
    """Stacked observations -> (point, velocity, goal), each (E, 2)."""
    return obs["state"][:, 2:], obs["state"][:, :2], obs["target"]


@pytest.mark.slow
def test_shepherds_learn_a_users_own_env():
    arena = PointArena(size=(4.0, 2.0), speed=0.1)  # velocity bins span +-0.3
    seeds = [0, 1]

    def play(agent):
        env = GoalVectorEnv([Room() for _ in seeds], (0.0, 0.0), arena, view_of=view_of)
        return run_batch(agent, env, seeds, 8000).green.sum(axis=0)

    # an open room looks the same from every cell: shared Ids fit (docs/own-env.md)
    shepherd = Shepherd(8, arena, 2, rng=0, alpha=0.3, gamma=0.95, velocity_bins=3, shared=True)
    learned = play(shepherd)
    chance = play(RandomAgent(2, rng=0))
    assert learned.min() > 5 * chance.max() > 0
