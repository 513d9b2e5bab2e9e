"""Shepherds and Multi-Shepherds: the Q-field, acting, learning, composition, bad input."""

import numpy as np
import pytest

from shepherd.agents.ids import td_update_run
from shepherd.agents.multi import MultiShepherd
from shepherd.agents.placement import Placement
from shepherd.agents.shepherd import Shepherd
from shepherd.env import Rules, WaterWorldVectorEnv
from shepherd.env.waterworld.spaces import waterworld_view

RULES = Rules(num_creeps=3)  # box [0, 44]^2


def obs_of(player, creeps):
    """One observation row from a player (x, y) and creeps [(is_good, x, y), ...]."""
    return np.array([[player[0], player[1], 0.0, 0.0] + [v for c in creeps for v in c]], float)


def test_field_is_the_weighted_sum_of_attended_ids():
    sh = Shepherd(2, RULES, rng=0, dtype="float64")  # 2 x 2 cells of 22 px
    sh.q[:] = np.random.default_rng(0).normal(size=sh.q.shape)
    obs = obs_of((5, 5), [(1, 30, 5), (0, 30, 5), (1, 40, 40)])
    s = 0  # (5, 5) is cell (0, 0)
    # creeps: green in cell (1, 0) = 2, red in cell 2 too, green in cell (1, 1) = 3
    want = 1.0 * sh.q[0, s, :, 2] - 1.0 * sh.q[0, s, :, 2] + 1.0 * sh.q[0, s, :, 3]
    np.testing.assert_allclose(sh.field(obs)[0], want)
    sh.attention = np.array([1.0, 1.0, 0.0, 2.0])  # stop listening to Id 2, double Id 3
    np.testing.assert_allclose(sh.field(obs)[0], 2.0 * sh.q[0, s, :, 3])


def test_act_takes_the_argmax_and_breaks_ties_uniformly():
    sh = Shepherd(2, RULES, rng=0, epsilon=0.0, dtype="float64")
    obs = obs_of((5, 5), [(1, 40, 40)] * 3)
    sh.q[0, 0, :, 3] = [0.1, 0.5, 0.2, 0.0, 0.5]  # actions 1 and 4 tie
    picks = np.array([sh.act(obs.copy())[0] for _ in range(2000)])
    assert set(picks) == {1, 4}
    assert 0.45 < (picks == 1).mean() < 0.55


def test_epsilon_explores_at_its_rate():
    sh = Shepherd(2, RULES, rng=1, epsilon=0.3)
    obs = obs_of((5, 5), [(1, 40, 40)] * 3)
    sh.q[0, 0, :, 3] = [1.0, 0, 0, 0, 0]
    picks = np.array([sh.act(obs.copy())[0] for _ in range(4000)])
    assert (picks != 0).mean() == pytest.approx(0.3 * 4 / 5, abs=0.03)


@pytest.mark.slow
def test_learn_updates_every_id_from_the_transition():
    sh = Shepherd(2, RULES, rng=0, alpha=0.5, gamma=0.9, dtype="float64")
    sh.q[:] = np.random.default_rng(2).normal(size=sh.q.shape)
    want = sh.q[0].copy()
    obs, next_obs = obs_of((5, 5), [(1, 9, 9)] * 3), obs_of((30, 5), [(1, 9, 9)] * 3)
    sh.learn(obs, np.array([2]), np.zeros(1), next_obs)
    td_update_run(want, 0, 2, 2, 2, 0.5, 0.9)  # s = cell 0, s' = cell (1, 0) = 2
    np.testing.assert_allclose(sh.q[0], want)
    sh.learn(obs, np.array([2]), np.zeros(1), next_obs, valid=np.array([False]))
    np.testing.assert_allclose(sh.q[0], want)  # a masked transition teaches nothing


def test_multishepherd_of_3_7_23_has_587_ids_and_sums_by_priority():
    multi = MultiShepherd.of([3, 7, 23], RULES, rng=0, priorities=[0.25, 0.5, 1.0])
    assert multi.num_ids == 587
    for sh in multi.shepherds:
        sh.q[:] = np.random.default_rng(sh.resolution).normal(size=sh.q.shape)
    obs = obs_of((10, 30), [(1, 20, 20), (0, 35, 2), (1, 3, 44)])
    want = sum(p * sh.field(obs) for p, sh in zip(multi.priorities, multi.shepherds))
    np.testing.assert_allclose(multi.combined(obs), want, rtol=1e-6)
    np.testing.assert_allclose(multi.fields(obs)[:, 2], multi.shepherds[2].field(obs), rtol=1e-6)


@pytest.mark.slow
def test_lexicographic_lets_the_first_decide_and_the_next_break_near_ties():
    multi = MultiShepherd.of(
        [2, 2],
        RULES,
        rng=0,
        priorities=[2.0, 1.0],
        mode="lexicographic",
        tolerance=0.1,
        epsilon=0.0,
        dtype="float64",
    )
    obs = obs_of((5, 5), [(1, 40, 40)] * 3)
    high, low = multi.shepherds
    high.q[0, 0, :, 3] = [0.50, 0.48, 0.10, 0.0, 0.0]  # x 3 creeps: 0 and 1 within 0.1
    low.q[0, 0, :, 3] = [0.0, 1.0, 5.0, 0.0, 0.0]  # prefers 2, but 2 is out; 1 wins
    assert multi.act(obs)[0] == 1
    multi.tolerance = 0.0
    assert multi.act(obs.copy())[0] == 0
    multi.tolerance = -0.01  # refused when built (below): no action is within it of the best,
    assert {int(multi.act(obs.copy())[0]) for _ in range(60)} == set(range(5))  # so: random


def drive(agent, steps, seeds, start_step=0, hook=None):
    env = WaterWorldVectorEnv(len(seeds), num_creeps=8, continuous=True)
    obs, _ = env.reset(seed=list(seeds))
    actions_seen = []
    for t in range(steps):
        if hook:
            hook(start_step + t)
        a = agent.act(obs)
        next_obs, r, _, _, info = env.step(a)
        agent.learn(obs, a, r, next_obs, ~info["redealt"])
        obs = next_obs
        actions_seen.append(a)
    return np.array(actions_seen)


def test_a_shepherd_added_at_step_t_learns_from_t_on_and_the_others_keep_theirs():
    rules = Rules(num_creeps=8)
    multi = MultiShepherd.of([3], rules, rng=0)
    drive(multi, 300, [5])
    before = multi.shepherds[0].q.copy()
    newcomer = Shepherd(7, rules, rng=1)
    multi.add(newcomer, priority=0.5)
    np.testing.assert_array_equal(multi.shepherds[0].q, before)  # the add touched nothing
    assert not newcomer.q.any()
    drive(multi, 50, [6])
    assert newcomer.q.any()  # it learns from the first transition after joining
    assert multi.num_ids == 9 + 49
    removed = multi.remove(1)
    assert removed is newcomer and multi.num_ids == 9
    kept = removed.q.copy()
    drive(multi, 20, [7])
    np.testing.assert_array_equal(removed.q, kept)


@pytest.mark.slow
def test_changing_attention_mid_run_changes_the_field_not_the_learning():
    rules = Rules(num_creeps=8)
    a, b = (Shepherd(5, rules, rng=3, epsilon=0.0) for _ in range(2))

    def mute(step):
        if step == 100:
            b.attention = np.zeros(25, np.float32)  # b stops listening: field 0, ties

    acts_a = drive(a, 200, [9])
    acts_b = drive(b, 200, [9], hook=mute)
    np.testing.assert_array_equal(acts_a[:100], acts_b[:100])
    assert not np.array_equal(acts_a[100:], acts_b[100:])


@pytest.mark.parametrize(
    "make",
    [
        lambda rngs, e: Shepherd(7, Rules(num_creeps=8), e, rngs),
        lambda rngs, e: MultiShepherd.of([3, 7], Rules(num_creeps=8), e, rngs),
    ],
)
def test_a_run_does_not_depend_on_its_batch(make):
    seeds = [11, 12, 13]
    batched = make([np.random.default_rng(s) for s in seeds], 3)
    together = drive(batched, 400, seeds)
    for b, seed in enumerate(seeds):
        alone = make([np.random.default_rng(seed)], 1)
        np.testing.assert_array_equal(drive(alone, 400, [seed])[:, 0], together[:, b])


@pytest.mark.parametrize(
    "kwargs,match",
    [
        (dict(resolution=0), "resolution must be a positive integer"),
        (dict(resolution=2.5), "resolution must be a positive integer"),
        (dict(target="soft"), "target must be one of"),
        (dict(green_weight="big"), "green_weight must be a finite number"),
        (dict(red_weight=None), "red_weight must be a finite number"),
        (dict(alpha=1.5), r"alpha must be in \[0, 1\]"),
    ],
)
def test_bad_shepherd_arguments(kwargs, match):
    args = dict(resolution=3, rules=RULES)
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        Shepherd(**args)


def test_bad_multishepherd_arguments():
    with pytest.raises(ValueError, match="priorities must give one number per Shepherd"):
        MultiShepherd.of([3, 7], RULES, priorities=[1.0])
    with pytest.raises(ValueError, match=r"mode must be one of \('weighted', 'lexicographic'\)"):
        MultiShepherd.of([3], RULES, mode="vote")
    with pytest.raises(ValueError, match="priority must be a finite number"):
        MultiShepherd.of([3, 7], RULES, priorities=[1.0, "high"])
    with pytest.raises(ValueError, match="red_weights must give one number per resolution"):
        MultiShepherd.of([3, 7], RULES, red_weights=[0.0])
    with pytest.raises(ValueError, match="tolerance must be a finite number >= 0"):
        MultiShepherd.of([3, 7], RULES, mode="lexicographic", tolerance=-1e-3)


def test_green_share_scales_red_weights_by_the_greens_on_the_board():
    obs = np.zeros((2, 4 + 3 * 4))
    obs[0, 4::3] = [1, 0, 0, 0]  # run 0: one green of four creeps
    obs[1, 4::3] = [1, 1, 1, 0]  # run 1: three
    placement = Placement(waterworld_view(obs))
    assert np.array_equal(
        placement.weights(1.0, -0.5, "green_share"),
        [[1.0, -0.125, -0.125, -0.125], [1.0, 1.0, 1.0, -0.375]],
    )
    assert np.array_equal(placement.weights(1.0, -0.5), [[1, -0.5, -0.5, -0.5], [1, 1, 1, -0.5]])
    shepherd = Shepherd(3, RULES, 2, red_weight=-0.5, red_scale="green_share")
    shepherd.q[:] = 0.5
    assert np.array_equal(shepherd.field(obs)[:, 0], [0.5 * (1 - 0.375), 0.5 * (3 - 0.375)])
    with pytest.raises(ValueError, match=r"red_scale must be one of \('fixed', 'green_share'\)"):
        Shepherd(3, RULES, red_scale="greens")


def test_red_weights_give_each_shepherd_its_own_push():
    multi = MultiShepherd.of([3, 7, 23], RULES, red_weights=[0, -0.1, -0.25], red_weight=-9)
    assert [s.red_weight for s in multi.shepherds] == [0, -0.1, -0.25]
    assert [s.red_weight for s in MultiShepherd.of([3, 7], RULES, red_weight=-0.5).shepherds] == [
        -0.5,
        -0.5,
    ]
    # a red creep beside the player, no green: only the Shepherd that weighs reds feels it
    obs = np.zeros((1, 4 + 3 * 2))
    obs[0, :2] = 20.0
    obs[0, 4:7] = [0.0, 22.0, 20.0]  # red
    obs[0, 7:10] = [0.0, 40.0, 40.0]  # red
    for s in multi.shepherds:
        s.q[:] = 0.5
    fields = multi.fields(obs)[0]
    assert np.all(fields[0] == 0) and np.all(fields[1] < 0) and np.all(fields[2] < 0)
    assert np.allclose(fields[2], -0.25 * 0.5 * 2)


@pytest.mark.parametrize("target", ["max", "mean", "combined"])
@pytest.mark.parametrize("runs", [1, 4])
def test_fused_multishepherd_learning_equals_each_shepherd_alone(target, runs):
    rules = Rules(num_creeps=8)
    multi = MultiShepherd.of([3, 7, 23], rules, runs, rng=0, target=target, alpha=0.3, gamma=0.8)
    alone = [
        Shepherd(n, rules, runs, rng=0, target=target, alpha=0.3, gamma=0.8) for n in (3, 7, 23)
    ]
    env = WaterWorldVectorEnv(runs, num_creeps=8, continuous=True)
    obs, _ = env.reset(seed=list(range(runs)))
    for t in range(300):
        a = multi.act(obs)
        next_obs, r, _, _, info = env.step(a)
        valid = np.ones(runs, bool) if runs == 1 else np.arange(runs) != t % runs
        a_star = multi._choose(next_obs, np.ones((runs, 7)), 0.0) if target == "combined" else None
        multi.learn(obs, a, r, next_obs, valid)
        for sh in alone:
            sh.learn(obs, a, r, next_obs, valid, a_star)
        obs = next_obs
    for fused, single in zip(multi.shepherds, alone):
        np.testing.assert_array_equal(fused.q, single.q)
        assert fused.q.any()


def test_velocity_bins_extend_the_state_but_not_the_goals():
    sh = Shepherd(
        2, RULES, rng=0, velocity_bins=3, velocity_scale=30.0, alpha=1.0, gamma=0.5, dtype="float64"
    )
    assert sh.q.shape == (1, 4 * 9, 5, 4)  # S = K x V^2 states, still K = 4 Ids
    obs = np.array([[5, 30, -25.0, 0.0] + [1, 40, 40] * 3])  # cell (0, 1) = 1; v bins (0, 1)
    assert sh.states(obs)[0] == 1 * 9 + 0 * 3 + 1
    next_obs = np.array([[30, 30, 25.0, 25.0] + [1, 40, 40] * 3])  # cell 3; v bins (2, 2)
    sh.learn(obs, np.array([2]), np.zeros(1), next_obs)
    # alpha 1: Id 3 (the goal reached) -> 1, the others -> gamma * 0
    np.testing.assert_array_equal(sh.q[0, 10, 2], [0.0, 0.0, 0.0, 1.0])
    with pytest.raises(ValueError, match="velocity_bins must be a positive integer"):
        Shepherd(2, RULES, velocity_bins=0)


def test_velocity_edges_bin_the_velocity_unevenly():
    sh = Shepherd(2, RULES, rng=0, velocity_bins=4, velocity_edges=[-30, 0, 30], dtype="float64")
    assert sh.q.shape == (1, 4 * 16, 5, 4)
    obs = np.array([[5, 30, -31.0, 29.0] + [1, 40, 40] * 3])  # cell 1; v bins (0, 2)
    assert sh.states(obs)[0] == 1 * 16 + 0 * 4 + 2
    shared = Shepherd(2, RULES, rng=0, velocity_bins=4, velocity_edges=[-30, 0, 30], shared=True)
    assert shared.q.shape == (1, 9 * 16, 5, 9)
    with pytest.raises(ValueError, match="velocity_bins must match"):
        Shepherd(2, RULES, velocity_bins=3, velocity_edges=[-30, 0, 30])


@pytest.mark.parametrize("velocity_bins", [1, 3])
def test_field_map_row_k_is_the_field_with_the_player_in_cell_k(velocity_bins):
    sh = Shepherd(4, RULES, num_runs=2, rng=0, velocity_bins=velocity_bins, dtype="float64")
    sh.q[:] = np.random.default_rng(1).normal(size=sh.q.shape)
    sh.attention = np.random.default_rng(2).uniform(0, 2, size=sh.num_ids)
    creeps = [(1, 30, 5), (0, 12, 40), (1, 40, 40)]
    obs = np.concatenate([obs_of((5, 5), creeps), obs_of((20, 33), creeps[::-1])])
    obs[:, 2:4] = [[14.0, -20.0], [-3.0, 9.0]]  # the velocity cell is kept as it is
    centres = sh.grid.centres()  # (K, 2), in cell order
    for run in range(2):
        fmap = sh.field_map(obs, run)
        assert fmap.shape == (16, 5)
        for k in range(16):
            moved = obs.copy()
            moved[:, :2] = centres[k]
            np.testing.assert_allclose(fmap[k], sh.field(moved)[run], rtol=1e-12)
    assert not np.allclose(sh.field_map(obs, 0), sh.field_map(obs, 1))


def test_one_run_choice_equals_the_batched_choice():
    # choose() takes a plain-Python path for one run; it must pick what the batched path
    # picks for that row, ties (broken by the draws) and exploration included
    from shepherd.agents.base import argmax_random, choose, epsilon_greedy

    rng = np.random.default_rng(5)
    values = rng.integers(0, 3, size=(4000, 5)).astype(float)  # many ties
    u = rng.random((4000, 7))
    u[::97, :5] = 0.0  # draws of exactly 0 on tied actions: argmax's first-index rule
    batched = epsilon_greedy(argmax_random(values, u[:, :5]), 0.3, u[:, 5:], 5)
    one = [choose(values[i : i + 1], 0.3, u[i : i + 1])[0] for i in range(len(values))]
    np.testing.assert_array_equal(one, batched)
    assert choose(values[:1], 0.3, u[:1]).dtype == batched.dtype
