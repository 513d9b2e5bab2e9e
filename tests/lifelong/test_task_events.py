"""Task events: the game changes at exactly the scheduled step, and only from then on."""

import numpy as np
import pytest

from shepherd.env import Rules, WaterWorldVectorEnv
from shepherd.harness.events import EventError, task_events
from shepherd.lifelong.task import ScheduledEnv, ScheduledVectorEnv, flip_colours

E, SEEDS = 3, [5, 6, 7]


def _play(env, steps: int, seed: int = 0):
    """(obs list, rewards (T, E), green, red, redealt) under fixed pseudo-random actions."""
    actions = np.random.default_rng(seed).integers(0, 5, (steps, env.num_envs))
    obs, _ = env.reset(seed=SEEDS)
    out = dict(obs=[obs], reward=[], green=[], red=[], redealt=[])
    for a in actions:
        obs, r, _, _, info = env.step(a)
        out["obs"].append(obs)
        for key, value in (("reward", r), ("green", info["green"]), ("red", info["red"])):
            out[key].append(np.array(value))
        out["redealt"].append(np.array(info["redealt"]))
    return {k: (v if k == "obs" else np.array(v)) for k, v in out.items()}


def _events(*items):
    return task_events({"name": "waterworld", "events": list(items)}, 10_000)


def test_a_swap_shows_the_other_colours_from_its_step_and_leaves_the_game_as_it_was():
    plain = _play(WaterWorldVectorEnv(E, num_creeps=8, continuous=True), 400)
    swap = _play(
        ScheduledVectorEnv(
            WaterWorldVectorEnv(E, num_creeps=8, continuous=True),
            _events({"step": 150, "swap": True}),
        ),
        400,
    )
    # the game is PLE's throughout: the same rewards and positions every step
    np.testing.assert_array_equal(plain["reward"], swap["reward"])
    for before, after in zip(plain["obs"], swap["obs"]):
        np.testing.assert_array_equal(before[:, :4], after[:, :4])
    # observations 0..150 (those the agent acts on at steps 0..150 are obs[0..150]) ...
    for t in range(151):
        np.testing.assert_array_equal(plain["obs"][t], swap["obs"][t])
    # ... then the flags are flipped, and the catches of step 150 on are counted by them
    flags = slice(4, None, 3)
    for t in range(151, 401):
        np.testing.assert_array_equal(swap["obs"][t][:, flags], 1 - plain["obs"][t][:, flags])
    np.testing.assert_array_equal(swap["green"][:150], plain["green"][:150])
    np.testing.assert_array_equal(swap["green"][150:], plain["red"][150:])
    np.testing.assert_array_equal(swap["red"][150:], plain["green"][150:])
    assert plain["green"][150:].sum() > 0  # the check above saw catches


def test_a_second_swap_swaps_back():
    twice = _play(
        ScheduledVectorEnv(
            WaterWorldVectorEnv(E, num_creeps=8, continuous=True),
            _events({"step": 100, "swap": True}, {"step": 200, "swap": True}),
        ),
        300,
    )
    plain = _play(WaterWorldVectorEnv(E, num_creeps=8, continuous=True), 300)
    np.testing.assert_array_equal(twice["obs"][250], plain["obs"][250])
    assert not np.array_equal(twice["obs"][150], plain["obs"][150])


def test_a_change_of_creeps_redeals_every_board_at_its_step_and_continues_the_streams():
    env = ScheduledVectorEnv(
        WaterWorldVectorEnv(E, num_creeps=8, continuous=True),
        _events({"step": 50, "num_creeps": 4}),
    )
    run = _play(env, 120)
    plain = _play(WaterWorldVectorEnv(E, num_creeps=8, continuous=True), 120)
    for t in range(50):  # rows 0..49 as without the event
        np.testing.assert_array_equal(run["reward"][t], plain["reward"][t])
    assert run["obs"][50].shape == (E, 4 + 3 * 8)
    assert run["obs"][51].shape == (E, 4 + 3 * 4)
    assert run["redealt"][50].all() and not run["redealt"][49].any()
    # the re-deal draws where a board's stream stood: boards dealt with 8 creeps by seed
    # s, then 4, are those of a board that drew the 8 and then re-dealt 4 itself
    ref = WaterWorldVectorEnv(E, num_creeps=8, continuous=True)
    ref.reset(seed=SEEDS)
    actions = np.random.default_rng(0).integers(0, 5, (120, E))
    for a in actions[:50]:
        ref.step(a)
    ref.change_creeps(4)
    ref.step(actions[50])
    np.testing.assert_array_equal(ref.observe(), run["obs"][51])
    assert env.rules.num_creeps == 4 and env.observation_space.shape == (E, 16)


def test_two_runs_with_the_same_events_are_identical():
    runs = [
        _play(
            ScheduledVectorEnv(
                WaterWorldVectorEnv(E, num_creeps=8, continuous=True),
                _events({"step": 30, "num_creeps": 5}, {"step": 60, "swap": True}),
            ),
            200,
        )
        for _ in range(2)
    ]
    for key in ("reward", "green", "red", "redealt"):
        np.testing.assert_array_equal(runs[0][key], runs[1][key])


def test_the_one_env_wrapper_swaps_as_the_vector_env_does():
    from shepherd.env.waterworld.envs import WaterWorld

    single = ScheduledEnv(
        WaterWorld(num_creeps=8, continuous=True), _events({"step": 20, "swap": True})
    )
    vector = ScheduledVectorEnv(
        WaterWorldVectorEnv(1, num_creeps=8, continuous=True), _events({"step": 20, "swap": True})
    )
    o1, _ = single.reset(seed=5)
    o2, _ = vector.reset(seed=[5])
    for a in np.random.default_rng(1).integers(0, 5, 60):
        o1, r1, _, _, i1 = single.step(int(a))
        o2, r2, _, _, i2 = vector.step(np.array([a]))
        np.testing.assert_array_equal(o1, o2[0])
        assert (r1, i1["green"], i1["red"]) == (r2[0], i2["green"][0], i2["red"][0])


def test_flip_colours_flips_only_the_flags():
    obs = np.arange(10.0)[None].repeat(2, 0)
    obs[:, 4::3] = [1, 0]
    flip_colours(obs, 2)
    np.testing.assert_array_equal(obs[:, 4::3], [[0, 1], [0, 1]])
    np.testing.assert_array_equal(obs[:, :4], np.arange(4.0)[None].repeat(2, 0))


@pytest.mark.parametrize(
    "events, message",
    [
        ([{"step": 0, "swap": True}], "step must be an integer >= 1"),
        ([{"step": 10_000, "swap": True}], "not within the run's 10000 steps"),
        ([{"step": 5, "swap": False}], "swap must be true"),
        ([{"step": 5, "swap": True, "num_creeps": 3}], "one change"),
        ([{"step": 5, "walls": 3}], "unknown key(s) ['walls']"),
        ([{"step": 5, "maze_map": [[1]]}], "unknown key(s) ['maze_map']"),
        ([{"step": 5, "num_creeps": 0}], "num_creeps must be a resolution"),
        ({"step": 5}, "must be a list of events"),
        (["swap"], "must be a mapping"),
    ],
)
def test_bad_task_events_are_named(events, message):
    with pytest.raises(EventError) as err:
        task_events({"name": "waterworld", "events": events}, 10_000)
    assert message in str(err.value)


def test_num_creeps_cannot_change_in_the_real_ple():
    with pytest.raises(EventError, match="real PLE"):
        task_events({"name": "ple", "events": [{"step": 5, "num_creeps": 3}]})


def test_rules_stay_those_of_the_config_without_events():
    env = WaterWorldVectorEnv(E, num_creeps=8, continuous=True)
    assert env.rules == Rules(num_creeps=8)
