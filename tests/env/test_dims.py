"""Any number of axes (issue 7): D = 2 is PLE's game to the bit, D = 1 and D = 3 play the same
rules per axis, the engines agree, the spawn is RandomState's, the Shepherds scale to N^D."""

import math

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from shepherd.conf import CONF_DIR

from shepherd.agents.baselines import RandomAgent
from shepherd.agents.ids import td_update_run
from shepherd.agents.multi import MultiShepherd
from shepherd.agents.placement import Placement
from shepherd.agents.shepherd import Shepherd
from shepherd.env import Board, Boards, Rules, WaterWorld, WaterWorldVectorEnv
from shepherd.env.actions import ACTION_NAMES, THRUST
from shepherd.env.waterworld.single_nd import BoardND, make_board
from shepherd.env.waterworld.spaces import waterworld_view
from shepherd.env.waterworld.spawn import CreepSource, words_per_creep


def scalar_state(board) -> np.ndarray:
    d = board.rules.dims
    return np.array(
        board.pos + board.vel + [v for c in board.creeps for v in (float(c[0]), *c[1 : 1 + d])]
    )


def batched_state(boards: Boards, b: int) -> np.ndarray:
    order = boards.group_order()[b]
    creeps = np.column_stack([boards.good[b][order], boards.cpos[b][order]])
    return np.r_[boards.pos[b], boards.vel[b], creeps.ravel()]


# ---------------------------------------------------------------------------- actions
def test_action_tables_keep_ples_order_and_put_noop_last():
    assert Rules().action_names == ACTION_NAMES
    np.testing.assert_array_equal(Rules().thrust, THRUST)
    assert Rules(dims=1).action_names == ("left", "right", "noop")
    np.testing.assert_array_equal(Rules(dims=1).thrust, [[-1.0], [1.0], [0.0]])
    three = Rules(dims=3)
    assert three.action_names == ("up", "left", "right", "down", "in", "out", "noop")
    np.testing.assert_array_equal(three.thrust[:4, :2], THRUST[:4])  # PLE's four, z = 0
    np.testing.assert_array_equal(three.thrust[4:], [[0, 0, -1], [0, 0, 1], [0, 0, 0]])
    assert [Rules(dims=d).num_actions for d in (1, 2, 3)] == [3, 5, 7]


@pytest.mark.parametrize("dims", [0, 4, 2.0, True])
def test_bad_dims_are_refused_by_name(dims):
    with pytest.raises(ValueError, match="dims"):
        Rules(dims=dims)


def test_a_d2_board_refuses_other_rules():
    with pytest.raises(ValueError, match="dims=3"):
        Board(Rules(dims=3))


# ---------------------------------------------------------------------------- spawn
def ple_add_creep_nd(rng: np.random.RandomState, player, lo, hi, top_speed, dims):
    """PLE's `_add_creep` with size=D: the same RandomState calls in the same order."""
    kind = rng.choice([0, 1])
    dist = 0.0
    while dist < 1.5:
        pos = rng.uniform(lo, hi, size=dims)
        dist = math.sqrt(sum((p - c) ** 2 for p, c in zip(player, pos)))
    direction = rng.choice([-1, 1], dims)
    norm = math.sqrt(dims)
    speed = rng.rand() * top_speed
    jitter = rng.rand()
    return (kind == 0, *pos.tolist(), *(direction / norm).tolist(), speed, jitter)


@pytest.mark.parametrize("dims", [1, 3])
@pytest.mark.parametrize("seed", [0, 24, 2**31 - 1])
def test_spawn_equals_randomstate_calls(dims, seed):
    player = (24.0,) * dims
    source = CreepSource(seed, 3.0, 45.0, 12.0, dims)
    rng = np.random.RandomState(seed)
    for count in [8, 1, 3, 40, 2]:
        got = source.draw_at(count, player)
        want = [ple_add_creep_nd(rng, player, 3.0, 45.0, 12.0, dims) for _ in range(count)]
        assert got == want
    assert words_per_creep(dims) == 3 * dims + 5 and words_per_creep(2) == 11
    with pytest.raises(ValueError, match="draw_at"):  # the unrolled draw is D = 2's only
        source.draw(1, 24.0, 24.0)


def test_spawn_redraw_near_the_player_keeps_the_stream_aligned_in_3d():
    first = CreepSource(5, 3.0, 45.0, 12.0, 3).draw_at(1, (-100.0,) * 3)[0]
    player = first[1:4]
    source = CreepSource(5, 3.0, 45.0, 12.0, 3)
    rng = np.random.RandomState(5)
    got = source.draw_at(5, player)
    assert got == [ple_add_creep_nd(rng, player, 3.0, 45.0, 12.0, 3) for _ in range(5)]
    assert got[0][1:4] != first[1:4]


def test_3d_directions_are_the_eight_normalised_diagonals():
    rows = CreepSource(0, 3.0, 45.0, 12.0, 3).draw_at(800, (24.0,) * 3)
    dirs = np.array([r[4:7] for r in rows])
    np.testing.assert_allclose(np.abs(dirs), 1 / math.sqrt(3))
    assert len({tuple(np.sign(d)) for d in dirs}) == 8


# ---------------------------------------------------------------------------- engines
CONFIGS = [
    dict(num_creeps=8),
    dict(width=64, height=40, depth=56, num_creeps=5),
    dict(width=40, height=64, depth=32, num_creeps=3, fps=60),
]


@pytest.mark.parametrize("config", CONFIGS[:2], ids=["48", "64x40"])
@pytest.mark.parametrize("rule", ["round", "trunc"])
@pytest.mark.slow
def test_per_axis_board_at_d2_is_ples_board_to_the_bit(config, rule):
    """BoardND's loop over the axes is PLE's unrolled x/y code when D = 2."""
    rules = Rules(**config, collision=rule)
    actions = np.random.RandomState(3).randint(0, 5, size=3000)
    plain, general = Board(rules), BoardND(rules)
    plain.deal(9)
    general.deal(9)
    for t, a in enumerate(actions):
        if plain.over:
            plain.deal()
            general.deal()
        assert plain.step(int(a)) == general.step(int(a)), t
        np.testing.assert_array_equal(scalar_state(plain), scalar_state(general), err_msg=f"{t}")


@pytest.mark.parametrize("dims", [1, 3])
@pytest.mark.parametrize("config", CONFIGS, ids=["48", "64x40x56", "40x64x32"])
@pytest.mark.parametrize("rule", ["round", "trunc"])
@pytest.mark.parametrize("continuous", [False, True])
@pytest.mark.slow
def test_batched_equals_scalar_in_1d_and_3d(dims, config, rule, continuous):
    rules = Rules(**config, collision=rule, dims=dims, tick_reward=-0.01)
    seeds = [3, 0, 99, 12345, 7]
    boards = Boards(rules, len(seeds), continuous=continuous)
    boards.deal(seeds=seeds)
    singles = [make_board(rules, continuous) for _ in seeds]
    for board, seed in zip(singles, seeds):
        board.deal(seed)
    rng = np.random.RandomState(0)
    caught = 0
    for t in range(2500):
        actions = rng.randint(0, rules.num_actions, size=len(seeds))
        result = boards.step(actions)
        for b, board in enumerate(singles):
            assert board.step(int(actions[b])) == (
                result.reward[b],
                result.green[b],
                result.red[b],
                result.game_over[b],
                result.redealt[b],
            ), (t, b)
            np.testing.assert_array_equal(batched_state(boards, b), scalar_state(board))
        caught += result.green.sum() + result.red.sum()
        if not continuous and boards.over.any():
            finished = np.flatnonzero(boards.over)
            boards.deal(finished)
            for b in finished:
                singles[b].deal()
    assert caught > 0  # the catch and respawn paths ran


def test_3d_player_rules_by_hand():
    """Thrust on z only moves z; the z wall is y's strict test; friction per axis."""
    rules = Rules(dims=3, depth=40)  # r = 2, thrust 12, x and y in [0, 44], z in [0, 36]
    board = BoardND(rules)
    board.deal(0)
    board.creeps = []  # an empty board: nothing is caught, the player moves freely
    board.over = False
    assert board.pos == [24.0, 24.0, 20.0]
    board._move_player(5)  # "out", +z
    assert board.pos[:2] == [24.0, 24.0] and board.pos[2] == 20.0 + 12.0 / 30
    assert board.vel == [0.0, 0.0, 12.0 * 0.975]
    assert 43.0 + 30.0 * rules.dt == 44.0  # lands exactly on the far walls:
    board._pos, board._vel = [43.0, 43.0, 35.0], [30.0, 30.0, 30.0]
    board._move_player(6)  # x clamps there (>=); y and z do not (>), so friction applies
    assert board.pos == [44.0, 44.0, 36.0] and board.vel == [0.0, 30.0 * 0.975, 30.0 * 0.975]
    board._move_player(6)  # past them: clamped, velocity zeroed
    assert board.pos == [44.0, 44.0, 36.0] and board.vel == [0.0, 0.0, 0.0]


def test_3d_collision_is_a_box():
    rules = Rules(dims=3, num_creeps=2)  # hit when every rounded offset is <= 3
    boards = Boards(rules, 1)
    boards.deal(seeds=[0])
    boards._pos[:, 0] = [20.0, 20.0, 20.0]
    boards._cpos[:, :, 0] = [[23.0, 23.0], [23.0, 23.0], [23.0, 24.0]]  # creep 1: z too far
    boards._cdir[:] = 0.0  # still
    np.testing.assert_array_equal(boards._collisions()[:, 0], [True, False])


# ---------------------------------------------------------------------------- envs
@pytest.mark.parametrize("dims", [1, 3])
def test_gymnasium_checker_passes(dims):
    check_env(WaterWorld(num_creeps=5, dims=dims), skip_render_check=True)
    check_env(
        WaterWorld(width=64, height=40, depth=56, num_creeps=3, dims=dims, continuous=True),
        skip_render_check=True,
    )


@pytest.mark.parametrize("dims", [1, 3])
@pytest.mark.slow
def test_vector_env_equals_single_env_and_has_the_d_layout(dims):
    seeds = [4, 5]
    venv = WaterWorldVectorEnv(2, num_creeps=4, dims=dims, continuous=True)
    envs = [WaterWorld(num_creeps=4, dims=dims, continuous=True) for _ in seeds]
    vobs, vinfo = venv.reset(seed=seeds)
    assert vobs.shape == (2, 2 * dims + (1 + dims) * 4)
    assert vinfo["player"].shape == (2, 2 * dims) and vinfo["creeps"].shape == (2, 4, 1 + dims)
    np.testing.assert_array_equal(vinfo["player"][0], [24.0] * dims + [0.0] * dims)
    np.testing.assert_array_equal(vobs, np.stack([e.reset(seed=s)[0] for e, s in zip(envs, seeds)]))
    rng = np.random.default_rng(0)
    for _ in range(1500):
        actions = rng.integers(0, 2 * dims + 1, size=2)
        vobs, vrew, *_ = venv.step(actions)
        for b, env in enumerate(envs):
            obs, rew, *_ = env.step(int(actions[b]))
            np.testing.assert_array_equal(vobs[b], obs)
            assert vrew[b] == rew
    assert venv.observation_space.contains(vobs)
    with pytest.raises(ValueError, match="action must be in"):
        venv.step(np.array([2 * dims + 1, 0]))


def test_only_two_axes_render():
    with pytest.raises(ValueError, match="dims=3"):
        WaterWorld(dims=3, render_mode="rgb_array")


# ---------------------------------------------------------------------------- Shepherds
RULES3 = Rules(dims=3, num_creeps=2)  # box [0, 44]^3


def test_3d_shepherd_has_n_cubed_ids_and_places_creeps_by_hand():
    sh = Shepherd(4, RULES3, rng=0)  # 4 bins of 11 px per axis
    assert sh.num_ids == 64 and sh.q.shape == (1, 64, 7, 64)
    # player (5, 30, 40) is cell (0, 2, 3); a creep at (12, 1, 23) is (1, 0, 2)
    obs = np.array([[5, 30, 40, 0, 0, 0, 1, 12, 1, 23, 0, 44, 44, 44]], float)
    cells = Placement(waterworld_view(obs, 3)).cells(sh.grid)
    np.testing.assert_array_equal(cells, [[0 * 16 + 2 * 4 + 3, 1 * 16 + 0 + 2, 63]])
    assert sh.states(obs)[0] == 11
    sh.q[0, 11, :, 18] = np.arange(7.0)  # green creep's Id pulls toward "out"
    sh.q[0, 11, :, 63] = 0.5 * np.arange(7.0)[::-1]  # red creep's Id pushes
    np.testing.assert_allclose(sh.field(obs)[0], np.arange(7.0) - 0.5 * np.arange(7.0)[::-1])


def test_3d_velocity_bins_and_multishepherd_sizes():
    sh = Shepherd(3, RULES3, velocity_bins=2, rng=0)
    assert sh.q.shape == (1, 27 * 8, 7, 27)
    multi = MultiShepherd.of([3, 5], RULES3, rng=0)
    assert multi.num_ids == 27 + 125
    with pytest.raises(ValueError, match="axes"):
        multi.add(Shepherd(3, Rules(num_creeps=2), rng=0))
    shared = Shepherd(3, RULES3, shared=True, rng=0)  # 3^3 wall contexts, 5^3 offsets
    assert shared.q.shape == (1, 27, 7, 125)
    obs = np.array([[5, 30, 40, 0, 0, 0, 1, 12, 1, 23, 0, 44, 44, 44]], float)
    shared.learn(obs, shared.act(obs), np.zeros(1), obs)
    assert shared.field_map(obs).shape == (27, 7)


@pytest.mark.slow
def test_3d_learning_updates_every_id_from_the_transition():
    sh = Shepherd(2, RULES3, rng=0, alpha=0.5, gamma=0.9, dtype="float64")  # 22 px bins
    sh.q[:] = np.random.default_rng(2).normal(size=sh.q.shape)
    want = sh.q[0].copy()
    creeps = [1, 9, 9, 9, 0, 40, 40, 40]
    obs = np.array([[5, 5, 5, 0, 0, 0] + creeps], float)  # cell (0, 0, 0) = 0
    next_obs = np.array([[5, 5, 30, 0, 0, 12] + creeps], float)  # cell (0, 0, 1) = 1
    sh.learn(obs, np.array([5]), np.zeros(1), next_obs)  # "out", +z
    td_update_run(want, 0, 5, 1, 1, 0.5, 0.9)
    np.testing.assert_allclose(sh.q[0], want)


@pytest.mark.slow
def test_1d_shepherd_learns_to_catch():
    """On a line with one creep, a Shepherd (N = 11, 4 px cells) trained off-policy for
    4,000 steps catches several times what uniform actions catch on the same boards."""
    rules, runs = Rules(num_creeps=1, dims=1), 4

    def catches(agent, steps, learn):
        env = WaterWorldVectorEnv(runs, num_creeps=1, dims=1, continuous=True)
        obs, _ = env.reset(seed=100)
        total = 0
        for _ in range(steps):
            actions = agent.act(obs)
            next_obs, _, _, _, info = env.step(actions)
            if learn:
                agent.learn(obs, actions, None, next_obs, ~info["redealt"])
            total += info["green"].sum()
            obs = next_obs
        return total

    uniform = catches(RandomAgent(runs, 0, rules.num_actions), 3000, learn=False)
    shepherd = Shepherd(11, rules, runs, rng=1, epsilon=0.1)
    catches(shepherd, 4000, learn=True)
    shepherd.epsilon = 0.05
    learned = catches(shepherd, 3000, learn=False)
    assert learned > 3 * uniform > 0, (uniform, learned)


# ---------------------------------------------------------------------------- configs
def _config(*overrides) -> dict:

    import shepherd.cli.run  # noqa: F401  (registers the schemas)
    from hydra import compose, initialize_config_dir
    from omegaconf import OmegaConf

    from shepherd.harness.checks import check

    conf = str(CONF_DIR)
    with initialize_config_dir(config_dir=conf, version_base="1.3"):
        cfg = compose(config_name="config", overrides=list(overrides))
    return check(OmegaConf.to_container(cfg, resolve=True))


@pytest.mark.parametrize(
    "override,match",
    [
        ("env.dims=4", r"env.dims must be one of \(1, 2, 3\)"),
        ("env.dims=0", "env.dims"),
        ("env.depth=0", "env.depth"),
    ],
)
def test_bad_dims_in_a_config_are_refused_by_name(override, match):
    from shepherd.harness.schema import ConfigError

    with pytest.raises(ConfigError, match=match):
        _config(override)


def test_the_real_ple_refuses_other_dims():
    from shepherd.harness.schema import ConfigError

    with pytest.raises(ConfigError, match="two axes"):
        _config("env=ple", "env.dims=3")


@pytest.mark.parametrize(
    "experiment,dims,names",
    [
        ("dims/dims3", 3, ["N3", "N5", "N7", "multi_3_5", "random", "greedy"]),
        ("dims/dims1", 1, ["N5", "N11", "N22", "multi_5_11_22", "random", "greedy"]),
    ],
)
def test_dims_experiments_compose_and_build(experiment, dims, names):
    from shepherd.harness.compose import compositions
    from shepherd.harness.factory import make_agent, make_env

    cfg = _config(f"experiment={experiment}")
    assert cfg["env"]["dims"] == dims and [c["name"] for c in compositions(cfg)] == names
    # the documented results are the paper's plain reading (agent=plain)
    assert all(
        c["velocity_bins"] == 1 and not c["shared"] and c["red_weight"] == -1.0
        for c in compositions(cfg)
        if c["kind"] in ("shepherd", "multi")
    )
    env = make_env(cfg["env"], 2)
    rules = env.rules
    obs, _ = env.reset(seed=[0, 1])
    for spec in compositions(cfg):
        actions = make_agent(spec, rules, [0, 1]).act(obs)
        assert actions.shape == (2,) and 0 <= actions.min() and actions.max() < 2 * dims + 1


def test_d2_runs_keep_their_hashes():
    """`dims` and `depth` at their D = 2 values, and no task events: the old identity."""
    from shepherd.harness.identity import fingerprint, run_hash

    cfg = _config()
    old_env = {k: v for k, v in cfg["env"].items() if k not in ("dims", "depth", "events")}
    spec = {"kind": "shepherd"}
    assert run_hash(cfg["env"], spec, 100, 0) == fingerprint(
        {"env": old_env, "agent": spec, "steps": 100, "seed": 0}
    )
    assert run_hash({**cfg["env"], "dims": 3}, spec, 100, 0) != run_hash(cfg["env"], spec, 100, 0)


@pytest.mark.parametrize("dims", [1, 3])
def test_a_d_axis_board_has_no_two_axis_position_that_never_moves(dims):
    """BoardND once inherited Board's x, y, vx, vy, set to 0.0 and never updated: a reader
    of board.x saw the player at 0 wherever it was. Its only position is pos and vel."""
    rules = Rules(dims=dims)
    board = make_board(rules)
    board.deal(0)
    plus_x = int(np.flatnonzero(rules.thrust[:, 0] > 0)[0])
    for _ in range(5):
        board.step(plus_x)
    assert board.pos[0] > rules.start[0]
    for name in ("x", "y", "vx", "vy"):
        assert not hasattr(board, name), name
    two_axes = Board(Rules())  # PLE's unrolled board keeps them
    two_axes.deal(0)
    assert [two_axes.x, two_axes.y] == two_axes.pos == list(Rules().start)
