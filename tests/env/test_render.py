"""Headless frames look like PLE's: white board, player and creep sprites where PLE puts them."""

import re

import numpy as np
import pytest

from shepherd.env import WaterWorld, WaterWorldVectorEnv
from shepherd.env.waterworld.render import BACKGROUND, BAD_COLOR, GOOD_COLOR, PLAYER_COLOR


def _color_at(frame, x, y):
    return tuple(int(v) for v in frame[y, x])


def test_rgb_frame_shows_board_player_and_creeps():
    env = WaterWorld(width=64, height=40, num_creeps=5, render_mode="rgb_array")
    _, info = env.reset(seed=3)
    frame = env.render()
    assert frame.shape == (40, 64, 3) and frame.dtype == np.uint8
    r = env.rules.radius
    px, py = (int(round(v)) for v in info["player"][:2])
    # PLE blits the player with its top-left corner at its position
    assert _color_at(frame, px + r, py + r) == PLAYER_COLOR
    colours = {tuple(c) for c in frame.reshape(-1, 3).tolist()}
    assert colours <= {BACKGROUND, PLAYER_COLOR, GOOD_COLOR, BAD_COLOR}
    assert (frame.reshape(-1, 3) == BACKGROUND).all(axis=1).mean() > 0.7
    for is_good, x, y in info["creeps"]:
        want = GOOD_COLOR if is_good else BAD_COLOR
        seen = _color_at(frame, int(np.floor(x + 0.5)), int(np.floor(y + 0.5)))
        assert seen in (want, GOOD_COLOR, BAD_COLOR)  # creeps drawn on top may overlap
    counts = {
        c: int((frame.reshape(-1, 3) == c).all(axis=1).sum()) for c in (GOOD_COLOR, BAD_COLOR)
    }
    goods = int(info["creeps"][:, 0].sum())
    assert (counts[GOOD_COLOR] > 0) == (goods > 0)
    assert (counts[BAD_COLOR] > 0) == (goods < 5)


def test_frames_follow_the_game_and_scale():
    env = WaterWorld(num_creeps=8, render_mode="rgb_array", render_scale=3)
    env.reset(seed=0)
    first = env.render()
    for _ in range(30):
        env.step(2)
    later = env.render()
    assert first.shape == (144, 144, 3) and not np.array_equal(first, later)


def test_human_mode_runs_headless():
    env = WaterWorld(num_creeps=3, render_mode="human")
    env.reset(seed=0)
    for _ in range(5):
        env.step(0)
    assert env.render() is None
    env.close()


def test_vector_env_renders_every_board():
    env = WaterWorldVectorEnv(num_envs=3, num_creeps=4, render_mode="rgb_array")
    env.reset(seed=0)
    frames = env.render()
    assert len(frames) == 3 and all(f.shape == (48, 48, 3) for f in frames)
    assert not np.array_equal(frames[0], frames[1])


@pytest.mark.parametrize("scale", [0, -2, 1.5, True, "2"])
@pytest.mark.parametrize("mode", [None, "rgb_array", "human"])
def test_a_bad_render_scale_is_refused_at_construction(scale, mode):
    for make in (
        lambda: WaterWorld(render_mode=mode, render_scale=scale),
        lambda: WaterWorldVectorEnv(2, render_mode=mode, render_scale=scale),
    ):
        with pytest.raises(
            ValueError,
            match=r"render_scale must be a positive integer or "
            rf"None.*got {re.escape(repr(scale))}",
        ):
            make()


def test_render_scale_none_and_positive_integers_are_accepted():
    assert WaterWorld(render_mode="rgb_array", render_scale=None).reset(seed=0)
    env = WaterWorldVectorEnv(1, render_mode="rgb_array", render_scale=np.int64(2))
    env.reset(seed=0)
    assert env.render()[0].shape == (96, 96, 3)
