"""Both engines replay the real PLE trace (seed 24) exactly, under both Rect rules."""

import json

import numpy as np
import pytest
from conftest import DATA

from shepherd.env import Board, Boards, Rules

TRACE = json.loads((DATA / "ple-trace-seed24.json").read_text())
RULE = {"pygame-2.6.1": "round", "pygame-2.1.3": "trunc"}
CASES = [
    (version, config)
    for version in RULE
    for config in TRACE[version]
    if isinstance(TRACE[version][config], dict)
]


def _creeps(rows):
    return [r[0] == "G" for r in rows], np.array([r[1:3] for r in rows], float)


def _batched_state(boards: Boards):
    order = boards.group_order()[0]
    return (np.r_[boards.pos[0], boards.vel[0]], list(boards.good[0][order]), boards.cpos[0][order])


def _single_state(board: Board):
    return (
        np.array([board.x, board.y, board.vx, board.vy]),
        [c[0] for c in board.creeps],
        np.array([c[1:3] for c in board.creeps]),
    )


@pytest.mark.parametrize("version,config", CASES)
@pytest.mark.slow
def test_engines_replay_ple_trace(version, config):
    run = TRACE[version][config]
    rules = Rules(**run["config"], collision=RULE[version])
    single = Board(rules)
    single.deal(run["env_seed"])
    batched = Boards(rules, 1)
    batched.deal(seeds=[run["env_seed"]])
    player, creeps_full = run["initial"]
    full = np.array([row[1:] for row in creeps_full])
    for player_now, good, cpos in (_single_state(single), _batched_state(batched)):
        np.testing.assert_allclose(player_now, player, rtol=0, atol=1e-9)
        assert good == [row[0] == "G" for row in creeps_full]
        np.testing.assert_allclose(cpos, full[:, :2], rtol=0, atol=1e-9)
    np.testing.assert_allclose(batched.cdir[0], full[:, 2:4], rtol=0, atol=1e-12)
    np.testing.assert_allclose(batched.cspeed[0], full[:, 4], rtol=0, atol=1e-12)
    for t, (action, reward, n_caught, player, rows) in enumerate(run["steps"]):
        s_reward, green, red, _, _ = single.step(action)
        b_result = batched.step(np.array([action]))
        assert s_reward == pytest.approx(reward, abs=1e-9), t
        assert b_result.reward[0] == pytest.approx(reward, abs=1e-9), t
        assert green + red == n_caught == b_result.green[0] + b_result.red[0], t
        good, cpos = _creeps(rows)
        for player_now, good_now, cpos_now in (_single_state(single), _batched_state(batched)):
            np.testing.assert_allclose(player_now, player, rtol=0, atol=1e-9, err_msg=f"step {t}")
            assert good_now == good, t
            np.testing.assert_allclose(cpos_now, cpos, rtol=0, atol=1e-9, err_msg=f"step {t}")
    stopped = run.get("stopped_at_game_over_before_step")
    assert single.over == batched.over[0] == (stopped is not None)
