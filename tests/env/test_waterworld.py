"""The Gymnasium face of the game: registration, vector entry point, spaces, checker, errors."""

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import shepherd
from shepherd.env import WaterWorld, WaterWorldVectorEnv


def test_registered_and_passes_env_checker():
    env = gymnasium.make(shepherd.ENV_ID, num_creeps=8)
    assert isinstance(env.unwrapped, WaterWorld)
    check_env(env.unwrapped, skip_render_check=True)
    check_env(
        WaterWorld(width=64, height=40, num_creeps=5, continuous=True), skip_render_check=True
    )


def test_make_vec_uses_the_batched_game():
    env = gymnasium.make_vec(
        shepherd.ENV_ID, num_envs=5, vectorization_mode="vector_entry_point", num_creeps=8
    )
    assert isinstance(env, WaterWorldVectorEnv)
    obs, info = env.reset(seed=10)
    assert obs.shape == (5, 4 + 3 * 8) and info["creeps"].shape == (5, 8, 3)
    assert env.observation_space.contains(obs)


@pytest.mark.parametrize("continuous", [False, True])
def test_vector_info_is_gymnasiums_sync_info_with_its_masks(continuous):
    # Gymnasium's own SyncVectorEnv of single games builds info with VectorEnv._add_info:
    # each key, then its mask `_key`; the batched game gives the same keys, dtypes and
    # values on every step (episode ends and NEXT_STEP autoresets included)
    def make(mode):
        return gymnasium.make_vec(
            shepherd.ENV_ID, num_envs=3, vectorization_mode=mode, continuous=continuous
        )

    sync, batched = make("sync"), make("vector_entry_point")
    pairs = [(sync.reset(seed=5)[1], batched.reset(seed=5)[1])]
    rng = np.random.default_rng(0)
    for _ in range(400):  # three creeps: boards clear and are dealt again
        actions = rng.integers(0, 4, 3)
        pairs.append((sync.step(actions)[4], batched.step(actions)[4]))
    for want, got in pairs:
        assert list(got) == list(want)
        assert "_green" in got and got["_green"].dtype == bool and got["_green"].all()
        for key, value in want.items():
            assert got[key].dtype == value.dtype and got[key].shape == value.shape, key
            np.testing.assert_array_equal(got[key], value, err_msg=key)
    assert any(info["redealt"].any() or info["game_over"].any() for info, _ in pairs)


def test_reset_seed_matches_ple_construction_and_continues_stream():
    env = WaterWorld(num_creeps=3)
    obs, info = env.reset(seed=24)
    np.testing.assert_array_equal(info["player"], [24.0, 24.0, 0.0, 0.0])
    # the first creep of PLE(WaterWorld(), rng=24), from the trace
    np.testing.assert_allclose(info["creeps"][0], [1.0, 15.36621991827716, 5.21989403660913])
    first = obs.copy()
    second, _ = env.reset()
    assert not np.array_equal(first, second)  # reset() deals on from the same stream
    again, _ = env.reset(seed=24)
    np.testing.assert_array_equal(again, first)


@pytest.mark.parametrize("continuous", [False, True])
@pytest.mark.slow
def test_vector_board_equals_single_env_with_autoreset(continuous):
    seeds = [4, 5, 6]
    venv = WaterWorldVectorEnv(num_envs=3, num_creeps=3, continuous=continuous)
    envs = [WaterWorld(num_creeps=3, continuous=continuous) for _ in seeds]
    vobs, _ = venv.reset(seed=seeds)
    obs = [env.reset(seed=s)[0] for env, s in zip(envs, seeds)]
    np.testing.assert_array_equal(vobs, np.stack(obs))
    pending = [False] * 3
    rng = np.random.default_rng(0)
    episodes = 0
    for t in range(6000):
        actions = rng.integers(0, 5, size=3)
        vobs, vrew, vterm, vtrunc, vinfo = venv.step(actions)
        for b, env in enumerate(envs):
            if pending[b]:  # NEXT_STEP autoreset: this step deals, as env.reset() does
                o, r, term = env.reset()[0], 0.0, False
                episodes += 1
            else:
                o, r, term, _, info = env.step(actions[b])
                assert info["green"] == vinfo["green"][b] and info["red"] == vinfo["red"][b]
            np.testing.assert_array_equal(vobs[b], o, err_msg=f"t={t} b={b}")
            assert vrew[b] == r and vterm[b] == term
            pending[b] = term
        assert venv.observation_space.contains(vobs)
    assert continuous or episodes > 5


def test_observation_stays_in_space_over_a_long_run():
    env = WaterWorld(width=64, height=40, num_creeps=8, continuous=True)
    env.reset(seed=1)
    rng = np.random.default_rng(1)
    for _ in range(5000):
        obs, *_ = env.step(int(rng.integers(5)))
        assert env.observation_space.contains(obs)


def test_info_after_reset_and_step():
    env = WaterWorld(num_creeps=8)
    _, info = env.reset(seed=0)
    assert set(info) >= {"player", "creeps", "green", "red", "game_over", "redealt"}
    _, _, _, _, info = env.step(4)
    assert info["creeps"].shape == (8, 3) and info["player"].shape == (4,)


@pytest.mark.parametrize(
    "name,value",
    [
        ("width", 0),
        ("width", -3),
        ("width", 48.5),
        ("height", "48"),
        ("num_creeps", 0),
        ("num_creeps", True),
        ("fps", 0),
        ("fps", 29.5),
    ],
)
def test_bad_sizes_name_the_argument(name, value):
    with pytest.raises(ValueError, match=f"{name} must be a positive integer"):
        WaterWorld(**{name: value})
    with pytest.raises(ValueError, match=name):
        WaterWorldVectorEnv(num_envs=2, **{name: value})


def test_bad_collision_rule_lists_the_allowed_ones():
    with pytest.raises(ValueError, match=r"collision must be one of \('round', 'trunc'\)"):
        WaterWorld(collision="floor")


@pytest.mark.parametrize("action", [5, -1, 2.5, "up"])
def test_action_outside_range_is_refused(action):
    env = WaterWorld()
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"action must be"):
        env.step(action)
    venv = WaterWorldVectorEnv(num_envs=2)
    venv.reset(seed=0)
    with pytest.raises(ValueError, match=r"action must be"):
        venv.step(np.array([0, action]) if not isinstance(action, str) else [0, action])
