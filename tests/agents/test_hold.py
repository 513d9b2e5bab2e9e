"""Held decisions (agent.hold) and the maze's scripted controller."""

from dataclasses import asdict

import numpy as np
import pytest

from shepherd.agents.base import Agent
from shepherd.agents.baselines import PathFollowAgent, RandomAgent
from shepherd.agents.hold import HeldActions
from shepherd.agents.shepherd import Shepherd
from shepherd.env.goal.pointmaze import arena_of, make_goal_vector_env
from shepherd.env.waterworld.rules import Rules
from shepherd.harness.envs import goal_task
from shepherd.harness.runner import run_batch
from shepherd.harness.schema import GoalEnvConfig


class Script(Agent):
    """Acts 0, 1, 2, ... in turn and writes down what it is asked to learn."""

    def __init__(self, num_runs=2):
        self.num_runs, self.calls, self.lessons = num_runs, 0, []

    def act(self, obs):
        self.calls += 1
        return np.full(self.num_runs, self.calls - 1)

    def learn(self, obs, actions, rewards, next_obs, valid=None):
        self.lessons.append((obs.copy(), actions.copy(), rewards.copy(), next_obs, valid.copy()))


def test_a_held_decision_is_acted_k_steps_and_learned_once():
    inner = Script()
    held = HeldActions(inner, 3)
    obs = [np.full((2, 1), float(t)) for t in range(8)]
    acted = []
    for t in range(6):
        acted.append(held.act(obs[t]).tolist())
        valid = np.array([True, t != 4])  # run 1 restarts within the second decision
        held.learn(obs[t], acted[-1], np.array([1.0, 2.0]), obs[t + 1], valid)
    assert acted == [[0, 0]] * 3 + [[1, 1]] * 3 and inner.calls == 2
    assert len(inner.lessons) == 2
    (s0, a0, r0, n0, v0), (s1, a1, r1, n1, v1) = inner.lessons
    assert s0[0, 0] == 0 and n0[0, 0] == 3 and s1[0, 0] == 3 and n1[0, 0] == 6
    assert r0.tolist() == [3.0, 6.0] and v0.tolist() == [True, True]
    assert v1.tolist() == [True, False]


def test_hold_one_is_the_agent_itself():
    rules = Rules(num_creeps=3)
    from shepherd.env.waterworld.envs import WaterWorldVectorEnv

    def play(agent):
        env = WaterWorldVectorEnv(2, num_creeps=3, continuous=True)
        return run_batch(agent, env, [0, 1], 400).reward

    plain = play(Shepherd(5, rules, 2, rng=[np.random.default_rng(s) for s in (0, 1)]))
    held = Shepherd(5, rules, 2, rng=[np.random.default_rng(s) for s in (0, 1)])
    assert np.array_equal(play(HeldActions(held, 1)), plain)


def lifelong(maze="UMaze") -> dict:
    cfg = GoalEnvConfig(name="pointmass", maze=maze, protocol="lifelong", reset_target=True)
    return asdict(cfg)


def goals_of(agent, cfg, steps=3000, seeds=(0, 1)) -> float:
    env = make_goal_vector_env(goal_task(cfg), len(seeds))
    return run_batch(agent, env, list(seeds), steps).green.sum() / len(seeds)


@pytest.mark.parametrize("maze", ["UMaze", "Medium"])
@pytest.mark.slow
def test_the_scripted_controller_reaches_goal_after_goal(maze):
    cfg = lifelong(maze)
    arena, _ = arena_of(goal_task(cfg))
    scripted = goals_of(PathFollowAgent(arena, 2), cfg)
    randomly = goals_of(RandomAgent(2, [np.random.default_rng(s) for s in (0, 1)]), cfg)
    assert scripted >= 20 and randomly <= 5  # 3,000 steps: 30 s of simulated time


def test_the_scripted_controller_refuses_a_world_without_a_map():
    with pytest.raises(ValueError, match="needs a maze task"):
        PathFollowAgent(Rules(), 1)
