"""The PLE adapter: a clear error without `ple`, the same interface and numbers with it."""

import importlib.util
import sys

import fake_ple
import numpy as np
import pytest

from shepherd.env import WaterWorld
from shepherd.env.waterworld.ple_adapter import PLEWaterWorld

HAVE_PLE = importlib.util.find_spec("ple") is not None


def _run_both(adapter, ours, steps, seed):
    obs_a, _ = adapter.reset(seed=seed)
    obs_o, _ = ours.reset(seed=seed)
    np.testing.assert_array_equal(obs_a, obs_o)
    rng = np.random.default_rng(seed)
    for t in range(steps):
        a = int(rng.integers(5))
        oa, ra, ta, _, ia = adapter.step(a)
        oo, ro, to, _, io = ours.step(a)
        np.testing.assert_allclose(oa, oo, rtol=0, atol=1e-9, err_msg=f"step {t}")
        assert (ra, ta, ia["green"], ia["red"]) == (ro, to, io["green"], io["red"]), t
        if ta:
            adapter.reset()
            ours.reset()


@pytest.mark.skipif(HAVE_PLE, reason="ple is installed")
def test_missing_ple_says_how_to_install(monkeypatch):
    monkeypatch.setitem(sys.modules, "ple", None)
    with pytest.raises(ImportError, match="not installed.*pip install"):
        PLEWaterWorld()


@pytest.mark.parametrize("continuous", [False, True])
@pytest.mark.slow
def test_adapter_plumbing_on_a_stand_in_ple(monkeypatch, continuous):
    fake_ple.install(monkeypatch)
    _run_both(
        PLEWaterWorld(num_creeps=3, continuous=continuous),
        WaterWorld(num_creeps=3, continuous=continuous),
        3000,
        2,
    )


@pytest.mark.skipif(not HAVE_PLE, reason="ple is not installed")
def test_real_ple_matches_our_game():
    import pygame

    rule = "round" if tuple(map(int, pygame.version.ver.split(".")[:2])) >= (2, 3) else "trunc"
    for creeps in (3, 8):
        _run_both(
            PLEWaterWorld(num_creeps=creeps, collision=rule),
            WaterWorld(num_creeps=creeps, collision=rule),
            3000,
            24,
        )


def test_two_adapter_games_render_their_own_screens(monkeypatch):
    # PLE points every game's screen at pygame's one display; the adapter gives each game
    # its own, so two games of different sizes render their own boards at their own sizes
    fake_ple.install(monkeypatch)
    sizes = [dict(width=48, height=48, num_creeps=8), dict(width=64, height=40, num_creeps=5)]
    theirs = [PLEWaterWorld(**size, render_mode="rgb_array") for size in sizes]
    ours = [WaterWorld(**size, render_mode="rgb_array") for size in sizes]
    for seed, (adapter, game) in enumerate(zip(theirs, ours)):
        adapter.reset(seed=seed)
        game.reset(seed=seed)
    assert all((env.render() == 0).all() for env in theirs)  # PLE: black before a step
    rng = np.random.default_rng(1)
    compared = 0
    for t in range(300):
        for adapter, game, size in zip(theirs, ours, sizes):
            action = int(rng.integers(5))
            terminated = adapter.step(action)[2]
            game.step(action)
            if terminated:  # PLE has not drawn the new deal yet: stop here
                break
            frame = adapter.render()
            assert frame.shape == (size["height"], size["width"], 3), t
            np.testing.assert_array_equal(frame, game.render(), err_msg=f"step {t}")
            compared += 1
        else:
            continue
        break
    assert compared >= 200  # frames of both games


def test_a_collision_rule_the_installed_pygame_does_not_play_is_refused(monkeypatch):
    from shepherd.env.waterworld.ple_adapter import installed_collision

    fake_ple.install(monkeypatch)
    rule = installed_collision()
    other = {"round": "trunc", "trunc": "round"}[rule]
    with pytest.raises(
        ValueError,
        match=rf"collision='{other}' .*pygame .* by '{rule}'.*"
        rf"use collision='{rule}'",
    ):
        PLEWaterWorld(collision=other)
    assert PLEWaterWorld(collision=rule).rules.collision == rule


def test_env_ple_with_another_collision_rule_stops_before_anything_is_written(tmp_path):
    from helpers import refused

    from shepherd.env.waterworld.ple_adapter import installed_collision

    other = {"round": "trunc", "trunc": "round"}[installed_collision()]
    out = tmp_path / "x"
    message = refused(
        "env=ple", f"env.collision={other}", "seeds=1", "steps=10", f"out={out}", cwd=tmp_path
    )
    assert "\n" not in message and f"env.collision='{other}'" in message, message
    assert not out.exists()
