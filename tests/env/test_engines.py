"""The scalar and batched engines agree with each other and with a literal PLE transcription
on other seeds, board sizes (non-square too), both Rect rules and long runs through resets."""

import numpy as np
import pygame
import pytest
from ple_mimic import MimicWaterWorld

from shepherd.env import Board, Boards, Rules

CONFIGS = [
    dict(width=48, height=48, num_creeps=8),
    dict(width=48, height=48, num_creeps=3),
    dict(width=64, height=40, num_creeps=5),
    dict(width=40, height=64, num_creeps=5),
    dict(width=128, height=96, num_creeps=12, fps=60),
]


def batched_state(boards: Boards, b: int) -> np.ndarray:
    order = boards.group_order()[b]
    creeps = np.column_stack([boards.good[b][order], boards.cpos[b][order]])
    return np.r_[boards.pos[b], boards.vel[b], creeps.ravel()]


def single_state(board: Board) -> np.ndarray:
    return np.array(
        [board.x, board.y, board.vx, board.vy]
        + [v for c in board.creeps for v in (float(c[0]), c[1], c[2])]
    )


@pytest.mark.parametrize("config", CONFIGS, ids=lambda c: "x".join(map(str, c.values())))
@pytest.mark.parametrize("rule", ["round", "trunc"])
@pytest.mark.slow
def test_single_matches_literal_ple_through_resets(config, rule):
    rules = Rules(**config, collision=rule)
    actions = np.random.RandomState(7).randint(0, 5, size=3000)
    for seed in (0, 11):
        board = Board(rules)
        board.deal(seed)
        mimic = MimicWaterWorld(**config, seed=seed, rule=rule)
        for t, a in enumerate(actions):
            if mimic.game_over():  # PLE's reset_game(): same stream, new board
                mimic.init()
                board.deal()
            reward = board.step(int(a))[0]
            assert reward == mimic.act(int(a)), (seed, t)
            np.testing.assert_array_equal(single_state(board), mimic.state(), err_msg=f"{t}")


@pytest.mark.skipif(
    tuple(map(int, pygame.version.ver.split(".")[:2])) < (2, 3),
    reason="pygame < 2.3 truncates Rect coordinates",
)
def test_collisions_agree_with_real_pygame_rects():
    rules = Rules(num_creeps=8)
    board = Board(rules)
    board.deal(3)
    mimic = MimicWaterWorld(num_creeps=8, seed=3, use_pygame_rects=True)
    rng = np.random.RandomState(1)
    for t in range(4000):
        if mimic.game_over():
            mimic.init()
            board.deal()
        a = int(rng.randint(0, 5))
        assert board.step(a)[0] == mimic.act(a), t
    np.testing.assert_array_equal(single_state(board), mimic.state())


@pytest.mark.parametrize("config", CONFIGS, ids=lambda c: "x".join(map(str, c.values())))
@pytest.mark.parametrize("rule", ["round", "trunc"])
@pytest.mark.parametrize("continuous", [False, True])
@pytest.mark.slow
def test_batched_board_b_is_bit_identical_to_single(config, rule, continuous):
    rules = Rules(**config, collision=rule, tick_reward=-0.01)
    seeds = [3, 0, 99, 12345, 7, 7]
    boards = Boards(rules, len(seeds), continuous=continuous)
    boards.deal(seeds=seeds)
    singles = [Board(rules, continuous=continuous) for _ in seeds]
    for board, seed in zip(singles, seeds):
        board.deal(seed)
    rng = np.random.RandomState(0)
    dealt = 0
    for t in range(2500):
        actions = rng.randint(0, 5, size=len(seeds))
        result = boards.step(actions)
        for b, board in enumerate(singles):
            reward, green, red, game_over, redealt = board.step(int(actions[b]))
            assert reward == result.reward[b], (t, b)  # exact, tick rounding included
            assert (green, red, game_over, redealt) == (
                result.green[b],
                result.red[b],
                result.game_over[b],
                result.redealt[b],
            )
            np.testing.assert_array_equal(batched_state(boards, b), single_state(board))
        if not continuous and boards.over.any():
            finished = np.flatnonzero(boards.over)
            boards.deal(finished)
            for b in finished:
                singles[b].deal()
            dealt += len(finished)
    assert (dealt > 0) or continuous or config["num_creeps"] > 5


@pytest.mark.slow
def test_continuous_play_redeals_and_pays_win_on_that_step():
    rules = Rules(num_creeps=3)
    boards = Boards(rules, 4, continuous=True)
    boards.deal(seeds=[0, 1, 2, 3])
    rng = np.random.RandomState(0)
    total_redeals = 0
    for _ in range(20000):
        result = boards.step(rng.randint(0, 5, size=4))
        assert not boards.over.any()  # a continuous board always holds a green creep
        assert np.array_equal(result.redealt, result.game_over)
        won = result.game_over
        expected = result.green - result.red + 5.0 * won
        np.testing.assert_array_equal(result.reward, expected)
        if won.any():  # the new deal: player at the centre, at rest
            np.testing.assert_array_equal(boards.pos[won], [[24.0, 24.0]] * won.sum())
            np.testing.assert_array_equal(boards.vel[won], 0.0)
        total_redeals += won.sum()
    assert total_redeals > 20


def test_reset_can_deal_an_all_red_board():
    rules = Rules(num_creeps=1)
    board = Board(rules)
    boards = Boards(rules, 1)
    for seed in range(50):
        board.deal(seed)
        boards.deal(seeds=[seed])
        assert board.over == boards.over[0]
        if board.over:
            assert board.step(0) == (0.0, 0, 0, False, False)  # PLE: act() does nothing
            assert boards.step(np.array([0])).reward[0] == 0.0
            return
    pytest.fail("no all-red deal in 50 seeds with one creep")


def test_frozen_board_does_not_move_while_others_do():
    rules = Rules(num_creeps=1)
    red_seed = next(s for s in range(100) if not _has_green(rules, s))
    green_seed = next(s for s in range(100) if _has_green(rules, s))
    boards = Boards(rules, 2)
    boards.deal(seeds=[red_seed, green_seed])
    before = batched_state(boards, 0)
    result = boards.step(np.array([2, 2]))
    np.testing.assert_array_equal(batched_state(boards, 0), before)
    assert result.reward[0] == 0.0 and boards.pos[1, 0] > 24.0


def _has_green(rules, seed):
    board = Board(rules)
    board.deal(seed)
    return not board.over


@pytest.mark.slow
def test_batched_rect_rounding_is_half_away_at_every_half_integer():
    # Boards rounds as floor(x + JUST_UNDER_HALF); check that against exact decimal
    # rounding on the 40 floats either side of every k and k + 1/2 up to 4,096 px, where
    # float rounding of the sum could go wrong, and on the notorious 0.49999999999999994.
    from decimal import ROUND_HALF_UP, Decimal

    from shepherd.env.waterworld.board import JUST_UNDER_HALF

    centres = np.repeat(np.arange(0, 4096, 0.5), 81)
    steps = np.tile(np.arange(-40, 41), len(centres) // 81)
    x = centres.copy()
    for _ in range(40):  # walk k ulps away from each centre, both ways
        x = np.where(steps > 0, np.nextafter(x, np.inf), x)
        x = np.where(steps < 0, np.nextafter(x, -np.inf), x)
        steps = steps - np.sign(steps)
    x = np.unique(np.r_[x[x >= 0], 0.49999999999999994, 0.5, 2.0**51 + 0.5])
    want = [float(Decimal(v).quantize(Decimal(1), ROUND_HALF_UP)) for v in x.tolist()]
    assert (Boards(Rules(), 2)._rect_shift == JUST_UNDER_HALF).all()  # what Boards adds
    assert (Boards(Rules(collision="trunc"), 2)._rect_shift == 0.0).all()
    np.testing.assert_array_equal(np.floor(x + JUST_UNDER_HALF), want)
