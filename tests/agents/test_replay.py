"""Experience replay (shepherd/agents/replay.py): a replayed transition is learned exactly as
the agent learns it, each run replays from its own stream alone or in any batch, and a
transition the run did not learn from is never replayed."""

import numpy as np
import pytest

from shepherd.agents.multi import MultiShepherd
from shepherd.agents.replay import ReplayBuffer, ReplayedAgent, replay_seed_sequence
from shepherd.agents.shepherd import Shepherd
from shepherd.env.goal.vector import PointArena
from shepherd.env.view import WorldView

ARENA = PointArena(size=(2.0, 2.0), speed=0.5)


def views(seed: int, steps: int, runs: int = 1) -> list[WorldView]:
    """A random walk of `runs` points towards one goal each, as a goal task's view gives."""
    rng = np.random.default_rng(seed)
    point = rng.uniform(0, 2, (runs, 2))
    goal = rng.uniform(0, 2, (runs, 1, 2))
    out = []
    for _ in range(steps + 1):
        velocity = rng.normal(0, 1, (runs, 2))
        point = np.clip(point + 0.2 * velocity, 0, 2)
        out.append(WorldView(point.copy(), velocity, goal, np.ones((runs, 1), bool)))
    return out


def stack(per_run: list[list[WorldView]]) -> list[WorldView]:
    """One batch's views from each run's own."""
    return [
        WorldView(
            *(
                np.concatenate([getattr(v[t], k) for v in per_run])
                for k in WorldView.__dataclass_fields__
            )
        )
        for t in range(len(per_run[0]))
    ]


def shepherd(runs: int, kernels: str = "numpy", **kw) -> Shepherd:
    args = dict(alpha=0.3, gamma=0.9, velocity_bins=3, dtype="float64", kernels=kernels)
    return Shepherd(4, ARENA, num_runs=runs, rng=0, **{**args, **kw})


def streams(seeds) -> list:
    return [np.random.default_rng(replay_seed_sequence(s)) for s in seeds]


def train(agent, path: list[WorldView], actions: np.ndarray, valid=None) -> None:
    for t in range(len(path) - 1):
        ok = None if valid is None else valid[t]
        agent.learn(path[t], actions[t], np.zeros(agent.num_runs), path[t + 1], ok)


def test_one_stored_transition_replayed_is_that_transition_learned_again():
    path = views(0, 1)
    replayed = ReplayedAgent(shepherd(1), 3, streams([0]))
    train(replayed, path, np.array([[2]]))
    by_hand = shepherd(1)
    for _ in range(4):  # learned once, then replayed three times: the only one stored
        by_hand.learn(path[0], np.array([2]), np.zeros(1), path[1])
    np.testing.assert_array_equal(replayed.q, by_hand.q)
    assert not np.array_equal(by_hand.q, shepherd(1).q)


def test_a_run_replays_the_same_alone_or_in_a_batch():
    seeds, steps = [3, 8], 60
    paths = [views(s, steps) for s in seeds]
    acts = np.random.default_rng(1).integers(0, 5, (steps, 2))
    batch = ReplayedAgent(shepherd(2), 5, streams(seeds))
    train(batch, stack(paths), acts)
    alone = ReplayedAgent(shepherd(1), 5, streams(seeds[1:]))
    train(alone, paths[1], acts[:, 1:])
    np.testing.assert_array_equal(batch.q[1], alone.q[0])


def test_numpy_and_numba_replay_the_same_bits():
    pytest.importorskip("numba")
    steps = 80
    path = stack([views(s, steps) for s in (0, 1, 2)])
    acts = np.random.default_rng(2).integers(0, 5, (steps, 3))
    tables = []
    for kernels in ("numpy", "numba"):
        multi = MultiShepherd(
            [
                Shepherd(
                    n,
                    ARENA,
                    num_runs=3,
                    rng=0,
                    alpha=0.3,
                    gamma=0.9,
                    velocity_bins=3,
                    kernels=kernels,
                )
                for n in (2, 4)
            ],
            mode="lexicographic",
            tolerance=0.01,
            rng=0,
            kernels=kernels,
        )
        agent = ReplayedAgent(multi, 7, streams([0, 1, 2]))
        train(agent, path, acts)
        tables.append([s.q.copy() for s in multi.shepherds])
    for a, b in zip(*tables):
        np.testing.assert_array_equal(a, b)


def test_a_transition_the_run_did_not_learn_from_is_never_replayed():
    path = views(5, 1, runs=2)
    agent = ReplayedAgent(shepherd(2), 10, streams([0, 1]))
    train(agent, path, np.array([[1, 1]]), valid=np.array([[True, False]]))
    fresh = shepherd(2).q
    assert not np.array_equal(agent.q[0], fresh[0])
    np.testing.assert_array_equal(agent.q[1], fresh[1])


def test_replay_draws_leave_the_agents_own_draws_alone():
    path = views(4, 30)
    acts = np.zeros((30, 1), np.intp)
    plain, replayed = shepherd(1), ReplayedAgent(shepherd(1), 2, streams([0]))
    for t in range(30):  # the two learn differently, but draw as many action uniforms
        for agent in (plain, replayed):
            agent.act(path[t])
            agent.learn(path[t], acts[t], np.zeros(1), path[t + 1])
    u_plain, u_replayed = plain.draws.next(), replayed.agent.draws.next()
    np.testing.assert_array_equal(u_plain, u_replayed)


def test_the_buffer_grows_and_gives_back_what_it_stored():
    buffer = ReplayBuffer()
    path = views(6, 600, runs=2)
    for t in range(600):
        buffer.add(path[t], np.array([t % 5, (t + 1) % 5]), path[t + 1], None)
    before, actions, after, valid = buffer.sample(np.array([0, 599]))
    np.testing.assert_array_equal(before.point[0], path[0].point[0])
    np.testing.assert_array_equal(after.point[1], path[600].point[1])
    assert actions.tolist() == [0, 0] and valid.all() and buffer.count == 600
