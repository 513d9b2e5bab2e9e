"""The brake action of a goal task (env.brake): one more discrete action that pushes against
the point's velocity, for every agent that plays discrete forces, and no trace in a hash
when off."""

import importlib.util
from dataclasses import asdict

import numpy as np
import pytest

from shepherd.env.goal.pointmaze import arena_of, make_goal_vector_env
from shepherd.env.goal.vector import forces
from shepherd.harness.envs import goal_task
from shepherd.harness.identity import game_identity, run_hash
from shepherd.harness.schema import GoalEnvConfig

HAS_SB3 = importlib.util.find_spec("stable_baselines3") is not None


def goal(**changes) -> dict:
    return asdict(GoalEnvConfig(name="pointmass", **changes))


def test_the_brake_pushes_against_each_axis_velocity_and_not_on_one_at_rest():
    velocity = np.array([[2.0, -0.5], [0.0, 3.0], [1.0, 1.0]])
    push = forces(np.array([5, 5, 2]), 2, 0.5, velocity)
    assert push.tolist() == [[-0.5, 0.5], [0.0, -0.5], [0.5, 0.0]]
    assert forces(np.array([0, 4]), 2, 1.0, velocity[:2]).tolist() == [[0, -1], [0, 0]]


def test_an_arena_with_a_brake_has_six_actions_and_names_it():
    arena, _ = arena_of(goal_task(goal(brake=True)))
    assert arena.num_actions == 6 and arena.action_names[-2:] == ("noop", "brake")
    assert arena_of(goal_task(goal()))[0].num_actions == 5


def test_braking_stops_the_ball_and_holds_it_near_where_it_stopped():
    env = make_goal_vector_env(goal_task(goal(brake=True, maze="Open", episode_steps=1000)), 1)
    obs, _ = env.reset(seed=[3])
    for _ in range(15):  # full speed to the right
        obs, *_ = env.step(np.array([2]))
    assert obs["observation"][0, 2] > 2.0
    for _ in range(20):
        obs, *_ = env.step(np.array([5]))
    stopped = obs["observation"][0].copy()
    assert np.abs(stopped[2:4]).max() < 0.3
    for _ in range(100):
        obs, *_ = env.step(np.array([5]))
    assert np.abs(obs["observation"][0, :2] - stopped[:2]).max() < 0.02


def test_a_brake_off_leaves_every_goal_task_hash_as_it_was():
    off, on = goal(), goal(brake=True)
    assert game_identity(off) == game_identity({k: v for k, v in off.items() if k != "brake"})
    assert "brake" in game_identity(on)
    spec = {"kind": "random", "name": "r"}
    assert run_hash(off, spec, 100, 0) != run_hash(on, spec, 100, 0)


@pytest.mark.skipif(not HAS_SB3, reason="needs the deep extra")
def test_deep_agents_on_discrete_forces_get_the_brake_too():
    from shepherd.agents.deep import DeepSettings
    from shepherd.agents.deep_goal import make_goal_recorder

    dqn = DeepSettings("dqn", gamma=0.99, her=True)
    outer, _ = make_goal_recorder(dqn, goal_task(goal(brake=True)), 0, 50)
    assert outer.action_space.n == 6
    outer.reset()
    for _ in range(12):
        obs, *_ = outer.step(3)
    assert obs["observation"][3] > 1.0
    for _ in range(20):
        obs, *_ = outer.step(5)
    assert abs(obs["observation"][3]) < 0.3


def test_one_composition_brakes_while_the_others_play_the_experiments_game(tmp_path):
    from helpers import config, quiet

    from shepherd.harness.factory import composition_env, make_agent, world_of
    from shepherd.harness.store import scan_folder
    from shepherd.harness.sweep import run_sweep

    comps = (
        "experiment.compositions=[{preset: maze_multi, name: plain},"
        " {preset: maze_multi, name: braking, brake: true}]"
    )
    cfg = config("env=pointmass", "steps=300", "seeds=1", "workers=1", "report=false", comps)
    out = tmp_path / "out"
    assert run_sweep({**cfg, "out": str(out)}, out, echo=quiet).finished
    runs = {r.agent: r for r in scan_folder(out).runs}  # neither left out as another game
    assert set(runs) == {"plain", "braking"}
    assert runs["braking"].config["env"] == runs["plain"].config["env"] == cfg["env"]
    assert runs["braking"].config["agent"]["brake"] is True
    assert "brake" not in runs["plain"].config["agent"]
    actions = {
        name: make_agent(
            r.config["agent"], world_of(composition_env(r.config["agent"], cfg["env"])), [0]
        ).rules.num_actions
        for name, r in runs.items()
    }
    assert actions == {"plain": 5, "braking": 6}
