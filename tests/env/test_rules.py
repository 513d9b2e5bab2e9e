"""Boards too small for PLE's rules are refused by name; the smallest allowed ones play.

PLE draws a creep centre in [1.5r, T - 1.5r] per axis and again while it is under 1.5 px
from the player, with no limit: from a position where every spawn point is that close the
draw never ends (shepherd.env.waterworld.rules, `board_fault`). These tests hold the rule to its
edges: the largest refused boards are refused, the smallest allowed ones deal and play.
"""

import signal

import numpy as np
import pytest

from shepherd.env import Boards, Rules, WaterWorld
from shepherd.env.waterworld.rules import _spawn_box, _stall_position, board_fault, radius_of
from shepherd.env.waterworld.single_nd import make_board
from shepherd.env.waterworld.spawn import decode_creeps

# (width, height, dims, depth), refused, and the value of the blamed argument one up (or
# the neighbour) that plays: the edges of the rule on every D and on the depth axis
EDGES = [
    # one axis: the width; r = 0 up to width 10
    ((3, 48, 1, 48), "width", (4, 48, 1, 48)),
    # PLE's two axes: squares, r = 0
    ((2, 2, 2, 48), "height", (3, 3, 2, 48)),
    ((2, 2, 2, 48), "height", (2, 3, 2, 48)),
    ((1, 1, 2, 48), "height", (1, 2, 2, 48)),
    # width 48 (r = 2): heights 1-3 do not fit, 6-8 stall the draw, 4, 5 and 9 up play
    ((48, 3, 2, 48), "height", (48, 4, 2, 48)),
    ((48, 8, 2, 48), "height", (48, 9, 2, 48)),
    ((48, 6, 2, 48), "height", (48, 5, 2, 48)),
    # width 20 (r = 1): height 2 plays, 3-5 stall, 6 up play
    ((20, 5, 2, 48), "height", (20, 6, 2, 48)),
    ((20, 3, 2, 48), "height", (20, 2, 2, 48)),
    # width 60 (r = 3): only the fit; at height 9 the spawn box is one point exactly 1.5 px
    # from the nearest player position, which is just far enough
    ((60, 5, 2, 48), "height", (60, 6, 2, 48)),
    ((60, 5, 2, 48), "height", (60, 9, 2, 48)),
    # three axes: cubes, then the depth (2r = 4 at width 48) and the height
    ((1, 1, 3, 1), "height", (2, 2, 3, 2)),
    ((48, 48, 3, 3), "depth", (48, 48, 3, 4)),
    ((48, 7, 3, 48), "height", (48, 8, 3, 48)),
]


def _rules(width, height, dims, depth, **kw):
    return Rules(width=width, height=height, dims=dims, depth=depth, **kw)


@pytest.mark.parametrize(
    "refused,name,plays", EDGES, ids=lambda v: "x".join(map(str, v)) if isinstance(v, tuple) else v
)
def test_the_largest_refused_board_is_refused_by_name(refused, name, plays):
    width, height, dims, depth = refused
    given = dict(zip(("width", "height", "depth"), refused[:2] + refused[3:]))[name]
    with pytest.raises(
        ValueError,
        match=rf"^{name}: board .*{name}={given}.* too small: "
        rf".*; {name} must be .*(at least \d+)",
    ):
        _rules(*refused)
    assert board_fault(*plays[:2], plays[2], plays[3]) is None


class _Hang(Exception):
    pass


def _play(rules, seeds, steps):
    """Deal and step both engines, continuous, failing (not hanging) on a stuck draw."""

    def stuck(*_):
        raise _Hang(f"a creep draw did not end on {rules}")

    old = signal.signal(signal.SIGALRM, stuck)
    signal.alarm(60)
    try:
        boards = Boards(rules, len(seeds), continuous=True)
        boards.deal(seeds=seeds)
        singles = [make_board(rules, continuous=True) for _ in seeds]
        for board, seed in zip(singles, seeds):
            board.deal(seed)
        rng = np.random.default_rng(0)
        caught = 0
        for _ in range(steps):
            actions = rng.integers(0, rules.num_actions, size=len(seeds))
            result = boards.step(actions)
            for b, board in enumerate(singles):
                assert board.step(int(actions[b]))[:3] == (
                    result.reward[b],
                    result.green[b],
                    result.red[b],
                )
            caught += int(result.green.sum() + result.red.sum())
        return caught
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)


@pytest.mark.parametrize(
    "plays", sorted({p for _, _, p in EDGES}), ids=lambda v: "x".join(map(str, v))
)
@pytest.mark.slow
def test_the_smallest_allowed_boards_deal_and_play(plays):
    rules = _rules(*plays, num_creeps=8)
    caught = _play(rules, list(range(6)), 400)
    # with r >= 1 creeps are caught (and redrawn where the player is); with r = 0 never
    assert (caught > 0) == (rules.radius >= 1)


@pytest.mark.parametrize(
    "refused",
    [e[0] for e in EDGES if board_fault(*e[0][:2], *e[0][2:]) == "spawn"],
    ids=lambda v: "x".join(map(str, v)),
)
def test_at_the_stall_position_no_drawn_centre_is_far_enough(refused):
    # the refusal is real: from the position the rule names, thousands of PLE draws of a
    # centre (decoded from a RandomState's words, as the engines draw them) are all under
    # 1.5 px away, so the redraw loop could not end
    width, height, dims, depth = refused
    player = np.array(_stall_position(width, height, dims, depth))
    lo = 1.5 * radius_of(width)
    hi = (height if dims >= 2 else width) - 1.5 * radius_of(width)
    words = np.random.RandomState(0)._bit_generator.random_raw(5000 * (3 * dims + 5))
    rows = decode_creeps(words.reshape(5000, -1), lo, hi - lo, 1.0, dims)
    centres = np.array([row[1 : 1 + dims] for row in rows])
    assert centres.min() >= _spawn_box(width, height, dims)[0] - 1e-12
    assert (np.sqrt(((centres - player) ** 2).sum(1)) < 1.5).all()


def test_the_rule_allows_every_size_past_its_bounds():
    # what the error message's "at least N" rests on (rules._working_values)
    for width in range(1, 200, 3):
        r = radius_of(width)
        for dims in (2, 3):
            assert all(
                board_fault(width, h, dims, 3 * r + 60) is None
                for h in range(3 * r + 4, 3 * r + 60)
            )
            for height in (1, 2 * r + 1, 3 * r, 3 * r + 2):
                far = max(height // 2 + 2 * r + 2, 4)
                assert len({board_fault(width, height, 3, d) for d in range(far, far + 40)}) == 1
    assert all(board_fault(w, 48, 1, 48) is None for w in range(4, 3000))
    assert board_fault(48, 48) is None and board_fault(48, 48, 3, 48) is None


def test_error_lists_every_working_height():
    with pytest.raises(ValueError, match=r"height must be 4-5 or at least 9 with width=48$"):
        Rules(width=48, height=7)
    with pytest.raises(ValueError, match=r"height must be 2 or at least 6 with width=20$"):
        Rules(width=20, height=4)
    with pytest.raises(ValueError, match=r"player at \(1, 1\) every such point"):
        Rules(width=2, height=2)
    for args in (dict(width=2, height=2), dict(dims=1, width=3)):
        with pytest.raises(ValueError, match="too small"):
            WaterWorld(**args)


def test_cli_refuses_a_tiny_board_in_one_line_and_writes_nothing(tmp_path):
    from helpers import refused

    out = tmp_path / "x"
    for args in (["env.width=2", "env.height=2"], ["env.dims=1", "env.width=3"]):
        message = refused(*args, "seeds=1", "steps=10", f"out={out}", cwd=tmp_path)
        assert "\n" not in message and "too small" in message, message
        assert message.count("env.") >= 1 and ("height" in message or "width" in message)
        assert not out.exists()


def test_rules_give_the_arguments_they_were_made_of():
    rules = Rules(width=64, num_creeps=5, tick_reward=-1, dims=3, depth=40)
    assert rules.arguments()["depth"] == 40 and "radius" not in rules.arguments()
    assert Rules(**rules.arguments()) == rules
    assert WaterWorld(**rules.arguments()).rules == rules
