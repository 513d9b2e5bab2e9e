"""Baselines behind the one agent interface."""

import numpy as np
import pytest

from shepherd.agents.baselines import GreedyVelocityAgent, MonolithicQ, RandomAgent
from shepherd.env import Rules, WaterWorldVectorEnv
from shepherd.env.waterworld.policies import greedy_velocity
from shepherd.harness.runner import run_batch

RULES = Rules(num_creeps=8)


def test_random_agent_is_uniform_and_reproducible():
    a = RandomAgent(4, rng=0)
    b = RandomAgent(4, rng=0)
    acts = np.array([a.act(None) for _ in range(3000)])
    np.testing.assert_array_equal(acts, np.array([b.act(None) for _ in range(3000)]))
    counts = np.bincount(acts.ravel(), minlength=5) / acts.size
    np.testing.assert_allclose(counts, 0.2, atol=0.02)


def test_greedy_agent_is_the_reference_policy():
    env = WaterWorldVectorEnv(3, num_creeps=8, continuous=True)
    obs, _ = env.reset(seed=0)
    agent = GreedyVelocityAgent(RULES, 3)
    b = env.boards
    np.testing.assert_array_equal(
        agent.act(obs), greedy_velocity(b.pos, b.vel, b.good, b.cpos, RULES.speed)
    )


def test_monolithic_state_is_hand_computable():
    agent = MonolithicQ(RULES, 1, resolution=2, offset_resolution=2, rng=0)
    # player (5, 5): own cell 0; nearest green at (+40, +3) -> offset bins (1, 1) = 3;
    # nearest red at (-4, +30) -> bins (0, 1) = 1  =>  (0 * 4 + 3) * 4 + 1 = 13
    obs = np.array([[5, 5, 0, 0, 1, 45, 8, 0, 1, 35, 1, 44, 44] + [1, 46, 46] * 5], float)
    assert agent.states(obs)[0] == 13
    assert agent.num_states == 4 * 4 * 4


def test_monolithic_q_learns_from_the_game_reward():
    agent = MonolithicQ(RULES, 2, rng=0, dtype="float64")
    obs = np.zeros((2, 4 + 24))
    obs[:, 4::3] = 1.0
    nxt = obs.copy()
    nxt[:, 0] = 30.0
    agent.learn(obs, np.array([1, 1]), np.array([1.0, 0.0]), nxt)
    s = agent.states(obs)
    assert agent.q[0, s[0], 1] == pytest.approx(0.2) and agent.q[1, s[1], 1] == 0.0


@pytest.mark.parametrize(
    "make",
    [
        lambda: RandomAgent(2, rng=0),
        lambda: GreedyVelocityAgent(RULES, 2),
        lambda: MonolithicQ(RULES, 2, rng=0),
    ],
)
def test_baselines_run_in_the_runner(make):
    env = WaterWorldVectorEnv(2, num_creeps=8, continuous=True)
    trace = run_batch(make(), env, [0, 1], 500)
    assert trace.reward.shape == (500, 2)
    np.testing.assert_array_equal(trace.reward, trace.green - trace.red + 5.0 * trace.reset)
