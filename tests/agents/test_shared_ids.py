"""Shared (translation-tied) Ids: offsets, the update against absolute Ids, the Shepherd option."""

import numpy as np
import pytest

from shepherd.agents.grid import Grid
from shepherd.agents.ids import td_update
from shepherd.agents.multi import MultiShepherd
from shepherd.agents.shared_ids import OffsetIndex, shared_td_update
from shepherd.agents.shepherd import Shepherd
from shepherd.agents.tables import Rule, Transitions
from shepherd.env import Rules, WaterWorldVectorEnv
from shepherd.harness.factory import make_agent
from shepherd.harness.runner import run_batch
from shepherd.harness.schema import ConfigError

RULES = Rules(num_creeps=3)  # box [0, 44]^2


def obs_of(player, creeps, vel=(0.0, 0.0)):
    return np.array([[*player, *vel] + [v for c in creeps for v in c]], float)


def test_offsets_of_a_3x3_grid_by_hand():
    index = OffsetIndex(Grid(3, [0, 0], [1, 1]))  # offsets on a 5 x 5 grid, zero at 12
    assert index.num_offsets == 25 and index.centre == 12
    # from cell 4 (the middle) the goals are the middle 3 x 3 of the offsets
    np.testing.assert_array_equal(
        index.all_goals(np.array([4]))[0], [6, 7, 8, 11, 12, 13, 16, 17, 18]
    )
    # from the corner cell 0 goal 8 (the opposite corner) is offset (+2, +2) = 24
    assert index.offsets(np.array([[8, 0]]), np.array([0])).tolist() == [[24, 12]]
    np.testing.assert_array_equal(
        index.wall_context.reshape(3, 3), [[0, 1, 2], [3, 4, 5], [6, 7, 8]]
    )


@pytest.mark.parametrize("n, dims", [(3, 2), (4, 2), (3, 1), (2, 3)])
def test_the_window_view_is_the_gather(n, dims):
    index = OffsetIndex(Grid(n, [0] * dims, [1] * dims))
    table = np.arange(index.num_offsets).reshape((index.width,) * dims)
    for cell in range(n**dims):
        np.testing.assert_array_equal(
            table[index.window(cell)].ravel(), index.all_goals(np.array([cell]))[0]
        )


def expand(shared, index, num_vel):
    """The absolute (E, K V', A, K) Ids that a shared (E, V', A, O) table stands for."""
    e, _, a, _ = shared.shape
    k = len(index.padded)
    out = np.zeros((e, k * num_vel, a, k))
    for s in range(k):
        goals = index.all_goals(np.array([s]))[0]
        out[:, s * num_vel : (s + 1) * num_vel] = shared[..., goals]
    return out


@pytest.mark.parametrize("target", ["max", "mean", "combined"])
def test_shared_update_is_the_absolute_update_of_the_tied_ids(target):
    rng = np.random.default_rng(0)
    index = OffsetIndex(Grid(4, [0, 0], [1, 1]))
    e, v, k = 5, 2, 16
    shared = rng.normal(size=(e, v, 5, index.num_offsets))
    absolute = expand(shared, index, v)
    cell, nxt = rng.integers(0, k, e), rng.integers(0, k, e)
    vel, nvel, act = rng.integers(0, v, e), rng.integers(0, v, e), rng.integers(0, 5, e)
    a_star = rng.integers(0, 5, e) if target == "combined" else None
    rule = Rule(0.3, 0.9, target)
    shared_td_update(shared, Transitions(vel, act, nvel, nxt, cell, a_star=a_star), rule, index)
    td_update(absolute, Transitions(cell * v + vel, act, nxt * v + nvel, nxt, a_star=a_star), rule)
    for run in range(e):  # the one row every Id updated, seen through the offsets
        goals = index.all_goals(cell[run : run + 1])[0]
        np.testing.assert_allclose(
            shared[run, vel[run], act[run], goals],
            absolute[run, cell[run] * v + vel[run], act[run]],
        )


def test_shared_update_by_hand_on_a_2x2_grid():
    index = OffsetIndex(Grid(2, [0, 0], [1, 1]))  # offsets 3 x 3, zero at 4
    q = np.zeros((1, 1, 5, 9))
    q[0, 0, :, 3] = [0.5, 0.2, 0, 0, 0]  # offset (0, -1): goal one cell left along axis 1
    # from cell 0 = (0, 0), action 2, to cell 1 = (0, 1): goal 0 is now at offset (0, -1)
    # cell 0, velocity row 0, action 2, to cell 1, velocity row 0
    batch = Transitions(np.array([0]), np.array([2]), np.array([0]), np.array([1]), np.array([0]))
    shared_td_update(q, batch, Rule(0.5, 0.9), index)
    row = q[0, 0, 2]
    # goals 0..3 seen from cell 0 are offsets 4, 5, 7, 8
    assert row[4] == pytest.approx(0.5 * 0.9 * 0.5)  # goal 0: gamma max Q(offset 3) = 0.45
    assert row[5] == pytest.approx(0.5)  # goal 1 reached: cumulant 1
    assert row[7] == 0.0 and row[8] == 0.0  # the others bootstrap zeros
    assert row[[0, 1, 2, 3, 6]].tolist() == [0, 0, 0, 0, 0]  # no goal sits there from cell 0


def test_batched_shared_update_equals_one_run_at_a_time():
    rng = np.random.default_rng(1)
    index = OffsetIndex(Grid(5, [0, 0], [1, 1]))
    q = rng.normal(size=(4, 3, 5, index.num_offsets))
    looped = q.copy()
    cell, vel, act, nxt, nvel = [rng.integers(0, n, 4) for n in (25, 3, 5, 25, 3)]
    parts = (vel, act, nvel, nxt, cell)  # Transitions' order: rows, actions, rows', cells'
    shared_td_update(q, Transitions(*parts), Rule(0.2, 0.9), index)
    for run in range(4):
        one = Transitions(*[a[run : run + 1] for a in parts], runs=np.array([run]))
        shared_td_update(looped, one, Rule(0.2, 0.9), index)
    np.testing.assert_array_equal(q, looped)


def test_a_shared_shepherd_reads_its_field_through_offsets_and_contexts():
    sh = Shepherd(3, RULES, rng=0, shared=True, velocity_bins=3, dtype="float64")
    assert sh.q.shape == (1, 9 * 9, 5, 25)
    sh.q[:] = np.random.default_rng(3).normal(size=sh.q.shape)
    # player at (20, 20): cell 4 (the middle, context 4), velocity (0, 30) -> bins (1, 2)
    obs = obs_of((20, 20), [(1, 40, 20), (0, 5, 5), (1, 20, 20)], vel=(0.0, 30.0))
    table = 4 * 9 + 1 * 3 + 2
    # creeps in cells 7 = offset (+1, 0) -> 17, 0 = offset (-1, -1) -> 6, 4 -> 12
    want = sh.q[0, table, :, 17] - sh.q[0, table, :, 6] + sh.q[0, table, :, 12]
    np.testing.assert_allclose(sh.field(obs)[0], want)


@pytest.mark.slow
def test_shared_shepherds_batched_equal_alone_and_work_in_a_multishepherd():
    rules = Rules(num_creeps=8)
    seeds = [3, 4]

    def run(seed_list):
        agent = MultiShepherd.of(
            [3, 7],
            rules,
            len(seed_list),
            [np.random.default_rng(s) for s in seed_list],
            shared=True,
            velocity_bins=3,
        )
        env = WaterWorldVectorEnv(len(seed_list), num_creeps=8, continuous=True)
        return run_batch(agent, env, seed_list, 600).reward

    together = run(seeds)
    for i, seed in enumerate(seeds):
        np.testing.assert_array_equal(run([seed])[:, 0], together[:, i])


def test_the_config_key_reaches_the_shepherd_and_bad_values_are_refused():
    spec = dict(
        kind="shepherd",
        name="N5s",
        resolutions=[5],
        alpha=0.2,
        gamma=0.9,
        epsilon=0.05,
        q_init=0.0,
        target="max",
        green_weight=1.0,
        red_weight=-1.0,
        velocity_bins=1,
        velocity_scale=None,
        shared=True,
    )
    agent = make_agent(spec, RULES, [0])
    assert agent.shared and agent.q.shape == (1, 9, 5, 81)
    with pytest.raises(ConfigError, match="shared must be true or false"):
        make_agent({**spec, "shared": "yes"}, RULES, [0])


def test_field_map_of_a_shared_shepherd_is_the_field_with_the_player_in_each_cell():
    sh = Shepherd(3, RULES, rng=0, shared=True, velocity_bins=3, dtype="float64")
    sh.q[:] = np.random.default_rng(4).normal(size=sh.q.shape)
    creeps = [(1, 40, 20), (0, 5, 5), (1, 20, 20)]
    centres = sh.grid.centres()
    field_map = sh.field_map(obs_of((20, 20), creeps, vel=(-30.0, 0.0)))
    for k, centre in enumerate(centres):
        np.testing.assert_allclose(field_map[k], sh.field(obs_of(centre, creeps, (-30.0, 0.0)))[0])


@pytest.mark.parametrize("runs", [1, 3])
def test_a_masked_out_transition_teaches_a_shared_shepherd_nothing(runs):
    sh = Shepherd(4, RULES, runs, rng=0, shared=True, velocity_bins=3)
    sh.q[:] = np.random.default_rng(5).normal(size=sh.q.shape)
    before = sh.q.copy()
    obs = np.repeat(obs_of((5, 5), [(1, 9, 9)] * 3), runs, axis=0)
    next_obs = np.repeat(obs_of((30, 5), [(1, 9, 9)] * 3), runs, axis=0)
    sh.learn(obs, np.full(runs, 2), np.zeros(runs), next_obs, valid=np.zeros(runs, bool))
    np.testing.assert_array_equal(sh.q, before)
