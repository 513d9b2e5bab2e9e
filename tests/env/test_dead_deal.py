"""A dead first deal (no green creep) in continuous play: every engine re-deals it on the
first step, as PLE does through the adapter, and only the runs it moves get a new hash."""

import fake_ple
import numpy as np
import pytest

from shepherd.env import Boards, Rules, WaterWorld, WaterWorldVectorEnv, first_deal_is_dead
from shepherd.env.waterworld.ple_adapter import PLEVectorEnv, PLEWaterWorld
from shepherd.env.waterworld.single_nd import make_board

#: Seeds whose first deal is dead on PLE's default 48 x 48 board (found by dealing them).
DEAD_8 = [17, 354, 679, 737]
DEAD_3 = [7, 8, 14, 17]


def _dead_seeds(rules, count, live=False):
    """The first `count` seeds from 0 whose first deal is dead (or live), dealt directly."""
    found = []
    seed = 0
    while len(found) < count:
        board = make_board(rules)
        board.deal(seed)
        if board.over != live:
            found.append(seed)
        seed += 1
    return found


@pytest.mark.slow
def test_the_dead_seeds_are_dead_and_first_deal_is_dead_says_so():
    assert _dead_seeds(Rules(num_creeps=8), 4) == DEAD_8
    assert _dead_seeds(Rules(num_creeps=3), 4) == DEAD_3
    assert len(_dead_seeds(Rules(num_creeps=3), 13)) == 13
    assert _dead_seeds(Rules(num_creeps=3), 13)[-1] == 89  # 13 of seeds 0-99
    for dims in (1, 2, 3):
        rules = Rules(num_creeps=3, dims=dims)
        dead, live = _dead_seeds(rules, 3), _dead_seeds(rules, 3, live=True)
        assert [first_deal_is_dead(rules, s) for s in dead + live] == [True] * 3 + [False] * 3


def _step_info(info):
    return tuple(
        np.asarray(info[k]).tolist() for k in ("green", "red", "game_over", "redealt", "score")
    )


@pytest.mark.parametrize("creeps,seeds", [(8, DEAD_8), (3, DEAD_3 + [0, 1])])
@pytest.mark.slow
def test_single_env_matches_the_adapter_on_dead_first_deals(monkeypatch, creeps, seeds):
    fake_ple.install(monkeypatch)
    for seed in seeds:
        theirs = PLEWaterWorld(num_creeps=creeps, continuous=True)
        ours = WaterWorld(num_creeps=creeps, continuous=True)
        obs_t, info_t = theirs.reset(seed=seed)
        obs_o, info_o = ours.reset(seed=seed)
        np.testing.assert_array_equal(obs_o, obs_t)
        assert _step_info(info_o) == _step_info(info_t)
        assert info_o["game_over"] == (seed not in (0, 1))
        rng = np.random.default_rng(seed)
        for t in range(600):
            action = int(rng.integers(5))
            o_t, r_t, term_t, _, i_t = theirs.step(action)
            o_o, r_o, term_o, _, i_o = ours.step(action)
            np.testing.assert_array_equal(o_o, o_t, err_msg=f"seed {seed} step {t}")
            assert (r_o, term_o, _step_info(i_o)) == (r_t, term_t, _step_info(i_t)), (seed, t)
            if t == 0 and seed not in (0, 1):  # the dead deal: nothing played, re-dealt
                assert (r_o, i_o["game_over"], i_o["redealt"]) == (0.0, True, True)


@pytest.mark.parametrize("creeps,seeds", [(8, [16, 17, 354]), (3, [7, 8, 0, 14, 1])])
@pytest.mark.slow
def test_vector_env_matches_the_adapter_on_dead_first_deals(monkeypatch, creeps, seeds):
    fake_ple.install(monkeypatch)
    theirs = PLEVectorEnv(len(seeds), num_creeps=creeps, continuous=True)
    ours = WaterWorldVectorEnv(len(seeds), num_creeps=creeps, continuous=True)
    obs_t, info_t = theirs.reset(seed=seeds)
    obs_o, info_o = ours.reset(seed=seeds)
    np.testing.assert_array_equal(obs_o, obs_t)
    assert _step_info(info_o) == _step_info(info_t)
    rng = np.random.default_rng(5)
    for t in range(400):
        actions = rng.integers(0, 5, size=len(seeds))
        o_t, r_t, _, _, i_t = theirs.step(actions)
        o_o, r_o, _, _, i_o = ours.step(actions)
        np.testing.assert_array_equal(o_o, o_t, err_msg=f"step {t}")
        np.testing.assert_array_equal(r_o, r_t)
        assert _step_info(i_o) == _step_info(i_t), t


def _redealt_reference(rules, seed):
    """A continuous board dealt with `seed` and then, by hand, until a deal has a green:
    what the first step of continuous play must leave, whatever its action."""
    board = make_board(rules, continuous=True)
    board.deal(seed)
    while board.over:
        board.deal()
    return board


@pytest.mark.parametrize("dims", [1, 2, 3])
@pytest.mark.parametrize("creeps", [3, 8])
@pytest.mark.slow
def test_single_and_batched_engines_redeal_a_dead_first_deal(dims, creeps):
    rules = Rules(num_creeps=creeps, dims=dims, tick_reward=-0.01)
    dead = _dead_seeds(rules, 2)
    seeds = [dead[0], _dead_seeds(rules, 1, live=True)[0], dead[1]]
    batched = Boards(rules, len(seeds), continuous=True)
    batched.deal(seeds=seeds)
    singles = [make_board(rules, continuous=True) for _ in seeds]
    for board, seed in zip(singles, seeds):
        board.deal(seed)
    refs = [_redealt_reference(rules, seed) for seed in seeds]
    rng = np.random.default_rng(dims)
    for t in range(1500):
        actions = rng.integers(0, rules.num_actions, size=len(seeds))
        result = batched.step(actions)
        for b, (board, ref) in enumerate(zip(singles, refs)):
            got = board.step(int(actions[b]))
            assert got == (
                result.reward[b],
                result.green[b],
                result.red[b],
                result.game_over[b],
                result.redealt[b],
            ), (t, b)
            if t == 0 and b != 1:  # the dead deal pays 0 and is re-dealt, action unused
                assert got == (0.0, 0, 0, True, True)
            else:
                assert got == ref.step(int(actions[b])), (t, b)
            want = ref.observation()
            assert board.observation() == want, (t, b)
            order = batched.group_order()[b]
            creeps_b = np.column_stack([batched.good[b][order], batched.cpos[b][order]])
            np.testing.assert_array_equal(
                np.r_[batched.pos[b], batched.vel[b], creeps_b.ravel()], want
            )
        assert not batched.over.any()


def test_a_dead_deal_mid_run_is_redealt_on_the_next_step_too():
    # a deal asked for by hand (a vector env's reset_mask) that comes out dead
    rules = Rules(num_creeps=8)
    boards = Boards(rules, 2, continuous=True)
    boards.deal(seeds=[0, 1])
    boards.step(np.array([4, 4]))
    boards.deal([1], seeds=[17])
    assert boards.over.tolist() == [False, True]
    result = boards.step(np.array([2, 2]))
    assert (result.reward[1], result.game_over[1], result.redealt[1]) == (0.0, True, True)
    assert not result.redealt[0] and not boards.over.any()
    np.testing.assert_array_equal(boards.pos[1], rules.start)
    # a dead deal dealt over by hand before any step is not re-dealt twice
    boards.deal([0], seeds=[17])
    boards.deal([0], seeds=[16])
    assert not boards.step(np.array([4, 4])).redealt.any()


@pytest.mark.parametrize("dims", [1, 2, 3])
def test_without_continuous_a_dead_first_deal_stays_terminated(dims):
    rules = Rules(num_creeps=3, dims=dims)
    seed = _dead_seeds(rules, 1)[0]
    board = make_board(rules)
    board.deal(seed)
    boards = Boards(rules, 1)
    boards.deal(seeds=[seed])
    before = board.observation()
    for _ in range(3):
        assert board.step(0) == (0.0, 0, 0, False, False)  # PLE: act() does nothing
        result = boards.step(np.array([0]))
        assert (result.reward[0], result.game_over[0], result.redealt[0]) == (0.0, False, False)
    assert board.observation() == before and board.over and boards.over[0]
    if dims == 2:
        env = WaterWorld(num_creeps=3)
        _, info = env.reset(seed=seed)
        assert info["game_over"]
        _, reward, terminated, _, info = env.step(2)
        assert (reward, terminated, info["redealt"]) == (0.0, True, False)


@pytest.mark.slow
def test_env_ple_and_waterworld_give_the_same_runs_on_a_dead_first_deal(tmp_path, monkeypatch):
    from helpers import config, quiet

    from shepherd.harness.store import read_results
    from shepherd.harness.sweep import run_sweep

    fake_ple.install(monkeypatch)
    args = (
        "experiment=quick",
        "first_seed=16",
        "seeds=2",
        "steps=400",
        "workers=1",
        f"env.collision={fake_ple.RECT_RULE}",
    )  # the rule PLE plays here
    theirs = run_sweep(config(*args, "env=ple"), tmp_path / "ple", echo=quiet)
    ours = run_sweep(config(*args), tmp_path / "ours", echo=quiet)
    assert not theirs.failed and not ours.failed
    assert sorted(theirs.finished) == sorted(ours.finished) and len(ours.finished) == 8
    columns = ["agent", "seed", "step", "reward", "green", "red", "reset"]
    frames = [
        read_results(tmp_path / name)
        .sort_values(["agent", "seed", "step"])[columns]
        .reset_index(drop=True)
        for name in ("ple", "ours")
    ]
    assert frames[0].equals(frames[1])
    first = frames[1][frames[1].step == frames[1].step.min()]
    assert first.set_index(["agent", "seed"]).reset.xs(17, level="seed").all()  # re-dealt
    assert not first.set_index(["agent", "seed"]).reset.xs(16, level="seed").any()


@pytest.mark.slow
def test_only_runs_with_a_dead_first_deal_get_a_new_hash():
    from helpers import composed, config

    from shepherd.harness.compose import compositions
    from shepherd.harness.identity import run_hash

    # hashes computed before dead first deals were re-dealt (quick's N7, dims3's N3)
    cfg = config("experiment=quick")
    n7 = compositions(cfg)[0]
    assert run_hash(cfg["env"], n7, cfg["steps"], 16) == "b100d0e70573c213"  # kept
    assert run_hash(cfg["env"], n7, cfg["steps"], 17) not in ("beea12b2c82ec1c2", "")  # moved
    ple = composed("experiment=quick", "env=ple")["env"]  # its hash needs no 'ple' installed
    assert run_hash(ple, n7, cfg["steps"], 17) == "f5ed65098342cad1"  # the adapter always re-dealt
    cfg = config("experiment=dims/dims3")
    n3 = compositions(cfg)[0]
    assert first_deal_is_dead(Rules(num_creeps=8, dims=3), 94)
    assert run_hash(cfg["env"], n3, cfg["steps"], 93) == "b0d4b44f974f622a"
    assert run_hash(cfg["env"], n3, cfg["steps"], 94) != "28ada68a865e1d1f"
