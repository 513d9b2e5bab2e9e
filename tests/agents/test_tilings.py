"""Offset tilings (shepherd/agents/tiles.py): the shifted grids, a tiled Shepherd against
its tilings built one by one, T = 1 against today's agent, batched against looped, numpy
against numba, and agent.tilings' checks."""

import numpy as np
import pytest
from helpers import config, refused, tuned_multi

from shepherd.agents.execution import mean_fields
from shepherd.agents.grid import tiling_grid
from shepherd.agents.multi import MultiShepherd
from shepherd.agents.shepherd import Shepherd
from shepherd.agents.tiles import TiledShepherd, tiling_shifts
from shepherd.env import WaterWorldVectorEnv
from shepherd.harness.schema import ConfigError

# the numba signatures these compile (float64 tables, the n-step ring) are theirs alone:
# on one worker, a fresh clone compiles each once, not twice. The fused parity tests keep
# to stacks of at most four Shepherds (tilings [1, 1, 2]): numba types the tables' tuple
# by its length in fours (`fused.padded_tables`), and a stack of 5-8 would compile every
# stack kernel again (~10 s in a fresh clone) for the same code
pytestmark = pytest.mark.xdist_group("numba_variants")

TUNED = tuned_multi()  # conf/agent/multi_3_7_23.yaml's Shepherds
SHEPHERD = dict(velocity_bins=5, velocity_edges=[-36, -12, 12, 36], shared=True, alpha=0.3)


def test_the_shifts_are_t_over_t():
    assert tiling_shifts(1) == [0.0]
    assert tiling_shifts(4) == [0.0, 0.25, 0.5, 0.75]
    for bad in (0, -1, 2.0, True):
        with pytest.raises(ValueError, match="tilings must be a positive integer"):
            tiling_shifts(bad)


def test_uneven_shifts_are_sutton_and_bartos_odd_displacements():
    # axis d moves by (2d + 1) t / T mod 1: (1, 3) in two axes, (1, 3, 5) in three
    assert tiling_shifts(4, "uneven") == [0.0, (0.25, 0.75), (0.5, 0.5), (0.75, 0.25)]
    assert tiling_shifts(4, "uneven", 3)[1] == (0.25, 0.75, 0.25)
    assert tiling_shifts(8, "uneven")[3] == (0.375, 0.125)  # 3/8, 9/8 - 1
    assert tiling_shifts(1, "uneven") == [0.0]
    assert tiling_shifts(4, "diagonal") == tiling_shifts(4)
    with pytest.raises(ValueError, match="tiling offsets must be one of"):
        tiling_shifts(4, "random")


def test_a_grid_shifted_per_axis_moves_each_axis_by_its_own_fraction():
    # N = 4 over [0, 8] (w = 2), shifted by (1/4, 3/4) of a cell: x edges at -0.5, 1.5, ..
    # and y edges at -1.5, 0.5, 2.5, ..
    grid = tiling_grid(4, [0, 0], [8, 8], (0.25, 0.75))
    assert grid.bins == 5
    assert np.array_equal(grid.low, [-0.5, -1.5]) and np.array_equal(grid.high, [9.5, 8.5])
    points = np.array([[1.49, 0.49], [1.5, 0.5], [8.0, 8.0]])
    assert grid.bin_indices(points).tolist() == [[0, 0], [1, 1], [4, 4]]
    # the same shift on both axes is the diagonal tiling, to the bit
    same = tiling_grid(4, [0, 0], [8, 8], (0.5, 0.5))
    diagonal = tiling_grid(4, [0, 0], [8, 8], 0.5)
    assert np.array_equal(same.low, diagonal.low) and np.array_equal(same.high, diagonal.high)
    for bad in ((0.5,) * 3, (0.5, 1.0), [[0.5, 0.5]]):
        with pytest.raises(ValueError, match="one for all 2 axes or one per axis"):
            tiling_grid(4, [0, 0], [8, 8], bad)


def test_a_shifted_grid_has_one_more_bin_and_cells_one_width_wide():
    plain = tiling_grid(4, [0, 0], [8, 8])
    assert plain.bins == 4 and np.array_equal(plain.low, [0, 0])
    # N = 4 over [0, 8]: w = 2; shifted by half a cell: 5 bins over [-1, 9], edges at
    # -1, 1, 3, 5, 7, 9 (scale 0.5, exact)
    grid = tiling_grid(4, [0, 0], [8, 8], 0.5)
    assert grid.bins == 5 and np.array_equal(grid.low, [-1, -1])
    assert np.array_equal(grid.high, [9, 9])
    x = np.array([0.0, 0.99, 1.0, 2.99, 3.0, 6.99, 7.0, 8.0])
    assert grid.bin_indices(x[:, None].repeat(2, 1))[:, 0].tolist() == [0, 0, 1, 1, 2, 3, 4, 4]
    # row-major: (1.0, 8.0) is bin (1, 4), cell 1 x 5 + 4; (0, 0) is cell 0
    assert grid.cells(np.array([[1.0, 8.0], [0.0, 0.0], [7.0, 3.0]])).tolist() == [9, 0, 22]
    # a quarter of a cell: edges at -0.5, 1.5, ..
    quarter = tiling_grid(4, [0], [8], 0.25)
    assert quarter.cells(np.array([[1.49], [1.5], [8.0]])).tolist() == [0, 1, 4]
    with pytest.raises(ValueError, match=r"shift must be in \[0, 1\)"):
        tiling_grid(4, [0], [8], 1.0)


def _play(agents, steps=200, runs=2, seed=4, creeps=8):
    """Every agent acts on its own copy of one game; returns each one's actions (T, E),
    and the first agent's actions drive the game (so the others must agree to stay in
    step: the check is that their actions equal)."""
    env = WaterWorldVectorEnv(runs, num_creeps=creeps, continuous=True)
    obs, _ = env.reset(seed=seed)
    actions = [[] for _ in agents]
    for _ in range(steps):
        chosen = [agent.act(obs) for agent in agents]
        next_obs, reward, *_ = env.step(chosen[0])
        for agent, a, log in zip(agents, chosen, actions):
            agent.learn(obs, chosen[0], reward, next_obs)
            log.append(a)
        obs = next_obs
    return [np.array(a) for a in actions], obs


@pytest.mark.parametrize("kernels", ["numpy", "numba"])
def test_one_tiling_is_todays_shepherd_step_for_step(kernels):
    rules = WaterWorldVectorEnv(1).rules
    make = dict(kernels=kernels, **SHEPHERD)
    old = Shepherd(7, rules, 2, [np.random.default_rng(s) for s in (1, 2)], **make)
    tiled = TiledShepherd(7, rules, 2, [np.random.default_rng(s) for s in (1, 2)], 1, **make)
    (a_old, a_tiled), obs = _play([old, tiled])
    assert np.array_equal(a_old, a_tiled)
    assert old.q.any() and np.array_equal(old.q, tiled.tiles[0].q)
    assert np.array_equal(old.field(obs), tiled.field(obs))


@pytest.mark.parametrize("kernels", ["numpy", "numba"])
def test_multi_with_tilings_1_is_todays_multi(kernels):
    rules = WaterWorldVectorEnv(1).rules
    agents = [MultiShepherd.of([3, 7, 23], rules, 2, 5, kernels=kernels, **TUNED)] + [
        MultiShepherd.of([3, 7, 23], rules, 2, 5, kernels=kernels, tilings=t, **TUNED)
        for t in (1, [1, 1, 1])
    ]
    actions, obs = _play(agents, steps=300)
    for other in agents[1:]:
        assert all(type(s) is Shepherd for s in other.shepherds)
    for a, agent in zip(actions[1:], agents[1:]):
        assert np.array_equal(a, actions[0])
        for s, s0 in zip(agent.shepherds, agents[0].shepherds):
            assert np.array_equal(s.q, s0.q)


@pytest.mark.parametrize("shared", [True, False])
@pytest.mark.parametrize("kernels", ["numpy", "numba"])
def test_the_tiled_field_is_the_mean_of_shepherds_on_shifted_grids(shared, kernels):
    """Each tiling learns as a Shepherd on its shifted grid alone would, from the same
    transitions, and the tiled field is the mean of their fields."""
    rules = WaterWorldVectorEnv(1).rules
    make = dict(kernels=kernels, dtype="float64", velocity_bins=3, shared=shared, alpha=0.3)
    tiled = TiledShepherd(5, rules, 2, 0, 3, **make)
    alone = [Shepherd(5, rules, 2, 0, shift=t / 3, **make) for t in range(3)]
    assert [s.grid.bins for s in alone] == [5, 6, 6]
    assert tiled.num_ids == 25 + 36 + 36
    # a random walk, so the game does not depend on either agent
    env = WaterWorldVectorEnv(2, num_creeps=6, continuous=True)
    obs, _ = env.reset(seed=1)
    rng = np.random.default_rng(0)
    tiled_fields, mean_fields, first, second = [], [], [], []
    for _ in range(400):
        a = rng.integers(0, 5, 2)
        next_obs, reward, *_ = env.step(a)
        tiled.learn(obs, a, reward, next_obs)
        for s in alone:
            s.learn(obs, a, reward, next_obs)
        obs = next_obs
        tiled_fields.append(tiled.field(obs))
        fields = [s.field(obs) for s in alone]
        mean_fields.append(np.mean(fields, axis=0))
        first.append(fields[0])
        second.append(fields[1])
    for tile, s in zip(tiled.tiles, alone):
        assert s.q.any() and np.array_equal(tile.q, s.q)
    assert np.abs(mean_fields).max() > 1e-3  # the check can fail
    np.testing.assert_allclose(tiled_fields, mean_fields, rtol=1e-12, atol=1e-15)
    # the tilings see different cells, so their fields differ: the mean is not one of them
    assert not np.allclose(first, second)


def test_a_hand_computed_two_tiling_field():
    """N = 2 over [0, 44]: tiling 0 cuts at 22, tiling 1 (shift 1/2: 3 bins over [-11,
    55]) at 11 and 33. A player at (5, 5) and one green creep at (15, 5): tiling 0 sees
    the creep in the player's cell (offset (0, 0)), tiling 1 in the next one along axis 0
    (offset (1, 0), +5 on its 5 x 5 offset grid)."""
    rules = WaterWorldVectorEnv(1).rules
    tiled = TiledShepherd(2, rules, 1, 0, 2, kernels="numpy", dtype="float64", shared=True)
    t0, t1 = tiled.tiles
    assert t1.grid.bins == 3 and np.allclose(t1.grid.low, -11.0)
    points = np.array([[5.0, 5.0], [15.0, 5.0]])
    assert t0.grid.cells(points).tolist() == [0, 0]
    assert t1.grid.cells(points).tolist() == [0, 3]
    # the player's cell 0 touches the low walls on both axes: wall context (row) 0
    t0.q[0, 0, :, t0.table.index.centre] = [1.0, 2.0, 3.0, 4.0, 5.0]
    t1.q[0, 0, :, t1.table.index.centre + 5] = [10.0, 0.0, 0.0, 0.0, 20.0]
    t1.q[0, 0, :, t1.table.index.centre] = 100.0  # where tiling 0's offset would be
    obs = np.array([[5.0, 5.0, 0.0, 0.0, 1.0, 15.0, 5.0]])  # player, velocity, creep
    assert np.array_equal(tiled.field(obs), [[5.5, 1.0, 1.5, 2.0, 12.5]])
    assert tiled.act(obs).tolist() == [4] or tiled.epsilon > 0


@pytest.mark.slow
def test_batched_tilings_equal_one_run_at_a_time():
    rules = WaterWorldVectorEnv(1).rules
    seeds = (11, 12, 13)

    def make(runs, which):
        rngs = [np.random.default_rng(seeds[e]) for e in which]
        return MultiShepherd.of([3, 7, 23], rules, runs, rngs, tilings=[1, 2, 3], **TUNED)

    batched = make(3, range(3))
    singles = [make(1, [e]) for e in range(3)]
    env = WaterWorldVectorEnv(3, num_creeps=8, continuous=True)
    obs, _ = env.reset(seed=[1, 2, 3])
    for _ in range(200):
        a = batched.act(obs)
        looped = np.concatenate([s.act(obs[e : e + 1]) for e, s in enumerate(singles)])
        assert np.array_equal(a, looped)
        next_obs, reward, *_ = env.step(a)
        batched.learn(obs, a, reward, next_obs)
        for e, s in enumerate(singles):
            s.learn(obs[e : e + 1], a[e : e + 1], reward[e : e + 1], next_obs[e : e + 1])
        obs = next_obs
    tiles = [t for m in batched.shepherds for t in getattr(m, "tiles", [m])]
    for e, s in enumerate(singles):
        single_tiles = [t for m in s.shepherds for t in getattr(m, "tiles", [m])]
        for big, one in zip(tiles, single_tiles):
            assert np.array_equal(big.q[e], one.q[0])
    assert tiles[-1].q.any()


@pytest.mark.parametrize("mode", ["lexicographic", "weighted"])
@pytest.mark.parametrize("shared", [True, False])
def test_tilings_act_and_learn_the_same_on_both_kernels(mode, shared):
    pytest.importorskip("numba")
    rules = WaterWorldVectorEnv(1).rules
    args = dict(TUNED, mode=mode, shared=shared, tilings=[1, 1, 2])
    if not shared:
        args.update(velocity_bins=3, velocity_edges=[-12, 12])
    agents = [
        MultiShepherd.of([3, 7, 11], rules, 3, 5, kernels=k, **args) for k in ("numpy", "numba")
    ]
    assert agents[1].execution.fused is not None  # tiled and shifted grids fuse
    actions, obs = _play(agents, steps=250, runs=3)
    assert np.array_equal(actions[0], actions[1])
    assert np.array_equal(agents[0].fields(obs), agents[1].fields(obs))
    assert np.array_equal(agents[0].combined(obs), agents[1].combined(obs))
    for m0, m1 in zip(*(a.shepherds for a in agents)):
        for t0, t1 in zip(getattr(m0, "tiles", [m0]), getattr(m1, "tiles", [m1])):
            assert t0.q.any() and np.array_equal(t0.q, t1.q)


def test_the_multi_field_of_a_tiled_member_is_its_mean():
    rules = WaterWorldVectorEnv(1).rules
    agent = MultiShepherd.of([3, 7], rules, 2, 5, tilings=[1, 3], kernels="numpy", **SHEPHERD)
    env = WaterWorldVectorEnv(2, num_creeps=8, continuous=True)
    obs, _ = env.reset(seed=2)
    tiled, largest = agent.shepherds[1], 0.0
    for _ in range(300):
        a = agent.act(obs)
        next_obs, reward, *_ = env.step(a)
        agent.learn(obs, a, reward, next_obs)
        obs = next_obs
        fields = agent.fields(obs)  # (E, 2, A)
        tile_fields = np.stack([t.field(obs) for t in tiled.tiles], axis=1)
        assert np.array_equal(fields[:, 1], tile_fields.sum(axis=1) / 3)
        np.testing.assert_allclose(fields[:, 1], tiled.field(obs), rtol=1e-6, atol=1e-12)
        assert np.array_equal(fields[:, 0], agent.shepherds[0].field(obs))
        largest = max(largest, np.abs(tile_fields).max())
    assert largest > 1e-2


def test_tilings_are_refused_by_the_lists():
    rules = WaterWorldVectorEnv(1).rules
    with pytest.raises(ValueError, match="tilings must give one value per resolution"):
        MultiShepherd.of([3, 7], rules, tilings=[1, 2, 3])
    with pytest.raises(ValueError, match="tilings must be a positive integer, got 0"):
        MultiShepherd.of([3, 7], rules, tilings=[1, 0])
    with pytest.raises(ValueError, match="attention"):
        TiledShepherd(3, rules).attention = np.ones(9)


@pytest.mark.parametrize(
    "override",
    [
        "agent.tilings=0",
        "agent.tilings=-1",
        "agent.tilings=2.5",
        "agent.tilings=true",
        "agent.tilings=[1,2]",
        "agent.tilings=[1,1,0]",
    ],
)
def test_the_config_refuses_bad_tilings(override):
    with pytest.raises(ConfigError, match=r"^agent\.tilings \(composition \w+\) must be a"):
        config("experiment=single", "agent=multi_3_7_23", override)


@pytest.mark.parametrize(
    "overrides,message",
    [
        (["agent.tilings=4", "agent.tiling_offsets=diagnal"], "must be one of diagonal, uneven"),
        (["agent.tiling_offsets=uneven"], "uneven needs agent.tilings > 1"),
    ],
)
def test_the_config_refuses_bad_tiling_offsets(overrides, message):
    with pytest.raises(ConfigError, match=r"^agent\.tiling_offsets \(composition \w+\) " + message):
        config("experiment=single", "agent=multi_3_7_23", *overrides)


def test_uneven_offsets_are_named_and_leave_diagonal_specs_as_they_were():
    from shepherd.harness.compose import compositions

    diagonal = compositions(config("experiment=single", "agent=multi_tiled"))[0]
    assert "tiling_offsets" not in diagonal  # so the diagonal runs keep their hashes
    uneven = compositions(
        config("experiment=single", "agent=multi_tiled", "agent.tiling_offsets=uneven")
    )[0]
    assert uneven["name"] == "multi_3_7_23_t4u_m5" and uneven["tiling_offsets"] == "uneven"


def test_a_shepherd_takes_one_number_of_tilings():
    with pytest.raises(ConfigError, match="agent.tilings .* must be a positive integer"):
        config("experiment=single", "agent=shepherd", "agent.tilings=[2]")
    assert config("experiment=single", "agent=shepherd", "agent.tilings=2")


def test_the_cli_refuses_bad_tilings_in_one_line(tmp_path):
    message = refused(
        "seeds=1",
        "steps=50",
        "experiment=single",
        "agent=multi_3_7_23",
        "agent.tilings=[1,2]",
        cwd=tmp_path,
    )
    assert "\n" not in message and "agent.tilings" in message and "[3, 7, 23]" in message
    assert not list(tmp_path.iterdir())


def test_the_mean_of_tilings_fields_is_the_same_on_both_kernels():
    pytest.importorskip("numba")
    rng = np.random.default_rng(3)
    sizes = [1, 3, 9, 2]  # 9: numpy's pairwise sum would change the order from 8 on
    fields = rng.normal(size=(5, sum(sizes), 5)) * 10.0 ** rng.integers(-6, 6, (5, sum(sizes), 5))
    numpy_mean = mean_fields(fields, sizes)
    assert np.array_equal(mean_fields(fields, sizes, "numba"), numpy_mean)
    looped = [fields[:, 4 + t] for t in range(9)]
    total = looped[0].copy()
    for f in looped[1:]:
        total = total + f
    assert np.array_equal(numpy_mean[:, 2], total / 9)
    assert np.array_equal(numpy_mean[:, 0], fields[:, 0])


def test_tilings_are_refused_with_agent_events():
    with pytest.raises(ConfigError, match="agent.tilings .* cannot be combined with agent.events"):
        config(
            "experiment=single",
            "agent=multi_3_7_23",
            "agent.tilings=[1,1,2]",
            "agent.events=[{step: 10, swap: true}]",
        )


@pytest.mark.parametrize("n_step_max", [False, True])
def test_tilings_with_n_step_targets_are_the_same_on_both_kernels(n_step_max):
    """Tiles and n-step windows meet in the fused stack: every tiling keeps its own ring
    of states, and the compiled path must update them as the numpy one does."""
    pytest.importorskip("numba")
    rules = WaterWorldVectorEnv(1).rules
    args = dict(TUNED, tilings=[1, 1, 2], n_step=3, n_step_max=n_step_max)
    agents = [
        MultiShepherd.of([3, 7, 11], rules, 2, 5, kernels=k, **args) for k in ("numpy", "numba")
    ]
    assert agents[1].execution.fused is not None
    one_step = MultiShepherd.of(
        [3, 7, 11], rules, 2, 5, kernels="numpy", **TUNED, tilings=[1, 1, 2]
    )
    actions, obs = _play(agents + [one_step], steps=250)
    assert np.array_equal(actions[0], actions[1])
    n23 = [a.shepherds[2].tiles[0].q for a in (agents[0], one_step)]
    assert not np.array_equal(*n23)  # from the same transitions: the n-step targets took effect
    for m0, m1 in zip(*(a.shepherds for a in agents)):
        for t0, t1 in zip(getattr(m0, "tiles", [m0]), getattr(m1, "tiles", [m1])):
            assert t0.q.any() and np.array_equal(t0.q, t1.q)


@pytest.mark.slow
def test_uneven_tilings_act_and_learn_the_same_on_both_kernels_and_differ_from_diagonal():
    pytest.importorskip("numba")
    rules = WaterWorldVectorEnv(1).rules
    args = dict(TUNED, tilings=[2, 4, 4], n_step=3, n_step_max=True)
    agents = [
        MultiShepherd.of([3, 7, 11], rules, 2, 5, kernels=k, tiling_offsets="uneven", **args)
        for k in ("numpy", "numba")
    ]
    assert agents[1].execution.fused is not None
    tile = agents[0].shepherds[1].tiles[1]  # N7's second tiling: (1/4, 3/4) of a cell
    assert tile.shift == (0.25, 0.75)
    width = (tile.grid.high - tile.grid.low) / tile.grid.bins
    np.testing.assert_allclose(-tile.grid.low / width, [0.25, 0.75])
    diagonal = MultiShepherd.of([3, 7, 11], rules, 2, 5, kernels="numpy", **args)
    actions, _ = _play(agents + [diagonal], steps=250)
    assert np.array_equal(actions[0], actions[1])
    assert not np.array_equal(actions[0], actions[2])  # the offsets took effect
    for m0, m1 in zip(*(a.shepherds for a in agents)):
        for t0, t1 in zip(getattr(m0, "tiles", [m0]), getattr(m1, "tiles", [m1])):
            assert t0.q.any() and np.array_equal(t0.q, t1.q)
