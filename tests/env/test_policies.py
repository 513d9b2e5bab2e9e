"""Reference policies on our game reproduce the real PLE's measured statistics."""

import json

import numpy as np
import pytest
from conftest import DATA

from shepherd.env import Boards, Rules
from shepherd.env.waterworld.policies import greedy_velocity, play

STATS = json.loads((DATA / "ple-reference-stats.json").read_text())["summary"]
PYGAME = {"round": "pygame-2.6.1", "trunc": "pygame-2.1.3"}
SEEDS = [0, 1, 2, 3, 4]


def _boards(rule: str, creeps: int) -> Boards:
    boards = Boards(Rules(num_creeps=creeps, collision=rule), len(SEEDS), continuous=True)
    boards.deal(seeds=SEEDS)
    for b in np.flatnonzero(boards.over):  # the protocol re-deals an all-red first board
        boards.deal([b])
    return boards


def _reference(rule, config, policy):
    return STATS[PYGAME[rule]]["configs"][config][policy]


@pytest.mark.slow
@pytest.mark.parametrize("rule", ["round", "trunc"])
def test_greedy_velocity_matches_ple_with_8_creeps(rule):
    ref = _reference(rule, "ww48_c8_paper", "greedy_velocity")
    totals = play(_boards(rule, 8), "greedy_velocity", ref["steps_per_seed"])
    assert totals.reward.mean() == pytest.approx(ref["total_reward_mean"], rel=0.05)
    # our game is PLE's: the 5-seed figures come out exactly, not just within 5%
    assert totals.reward.mean() == pytest.approx(ref["total_reward_mean"], abs=1e-9)
    assert totals.reward.std(ddof=1) == pytest.approx(ref["total_reward_std"], abs=0.05)
    assert totals.green.mean() == pytest.approx(ref["green_mean"], abs=1e-9)
    assert totals.red.mean() == pytest.approx(ref["red_mean"], abs=1e-9)


@pytest.mark.slow
def test_random_policy_lies_within_ple_spread_over_150k_steps():
    ref = _reference("round", "ww48_c8_paper", "random")
    totals = play(
        _boards("round", 8),
        "random",
        ref["steps_per_seed"],
        action_seeds=[10000 + s for s in SEEDS],
    )
    spread = 2 * ref["total_reward_std"]
    assert abs(totals.reward.mean() - ref["total_reward_mean"]) <= spread
    assert totals.reward.mean() == pytest.approx(ref["total_reward_mean"], abs=1e-9)
    assert totals.game_overs.mean() == pytest.approx(ref["game_overs_mean"], abs=1e-9)


def test_greedy_velocity_on_three_creeps_matches_ple_quickly():
    ref = _reference("round", "ww48_c3_default", "greedy_velocity")
    totals = play(_boards("round", 3), "greedy_velocity", 5000)
    rate = totals.reward.mean() / 5000
    assert rate == pytest.approx(ref["total_reward_mean"] / ref["steps_per_seed"], rel=0.1)


def test_greedy_velocity_picks_the_thrust_toward_the_target():
    pos = np.array([[10.0, 10.0], [10.0, 10.0]])
    vel = np.zeros((2, 2))
    good = np.array([[True, False], [False, True]])
    cpos = np.array([[[30.0, 10.0], [10.0, 11.0]], [[11.0, 10.0], [10.0, 0.0]]])
    # board 0: nearest green is to the right; board 1: its only green is straight up
    np.testing.assert_array_equal(greedy_velocity(pos, vel, good, cpos, 12.0), [2, 0])
    # no green creep at all: noop
    assert greedy_velocity(pos[:1], vel[:1], np.zeros((1, 2), bool), cpos[:1], 12.0)[0] == 4
