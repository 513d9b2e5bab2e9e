"""The word-decoding creep source equals PLE's RandomState method calls, redraws included."""

import copy
import math

import numpy as np
import pytest

from shepherd.env.waterworld.spawn import CreepSource, decode_creeps, words_per_creep


def ple_add_creep(rng: np.random.RandomState, px, py, lo, hi, top_speed):
    """PLE's `_add_creep` draws, made with the RandomState methods PLE calls."""
    kind = rng.choice([0, 1])
    dist = 0.0
    while dist < 1.5:
        pos = rng.uniform(lo, hi, size=2)
        dist = math.sqrt((px - pos[0]) ** 2 + (py - pos[1]) ** 2)
    direction = rng.choice([-1, 1], 2)
    norm = math.sqrt(direction[0] ** 2 + direction[1] ** 2)
    speed = rng.rand() * top_speed
    jitter = rng.rand()
    return (kind == 0, pos[0], pos[1], direction[0] / norm, direction[1] / norm, speed, jitter)


@pytest.mark.parametrize("seed", [0, 1, 24, 2**31 - 1])
def test_source_matches_randomstate_calls(seed):
    source = CreepSource(seed, 3.0, 45.0, 12.0)
    rng = np.random.RandomState(seed)
    for count in [8, 1, 3, 1, 1, 40, 2]:  # crosses several buffer refills
        got = source.draw(count, 24.0, 24.0)
        want = [ple_add_creep(rng, 24.0, 24.0, 3.0, 45.0, 12.0) for _ in range(count)]
        assert got == want


def test_redraw_when_spawn_lands_on_player():
    # Put the player exactly where the first draw lands, forcing PLE's redraw loop; the
    # stream must then stay aligned for every later creep.
    first = CreepSource(5, 3.0, 45.0, 12.0).draw(1, -100.0, -100.0)[0]
    px, py = first[1], first[2]
    source = CreepSource(5, 3.0, 45.0, 12.0)
    rng = np.random.RandomState(5)
    got = source.draw(4, px, py) + source.draw(3, px, py)
    want = [ple_add_creep(rng, px, py, 3.0, 45.0, 12.0) for _ in range(7)]
    assert got == want
    assert got[0][1:3] != first[1:3]  # the close point was indeed redrawn


def test_draws_are_in_range():
    rows = CreepSource(0, 3.0, 45.0, 12.0).draw(2000, 24.0, 24.0)
    good, x, y, dx, dy, speed, jitter = (np.array(c) for c in zip(*rows))
    assert 0.4 < good.mean() < 0.6
    assert x.min() >= 3.0 and x.max() < 45.0 and y.min() >= 3.0 and y.max() < 45.0
    np.testing.assert_allclose(np.abs(dx), 1 / math.sqrt(2))
    assert set(np.sign(dy)) == {-1.0, 1.0}
    assert speed.min() >= 0 and speed.max() < 12.0 and jitter.max() < 1.0


@pytest.mark.parametrize("dims", [1, 2, 3])
def test_decode_creeps_equals_the_scalar_draw_bit_for_bit(dims):
    far = (-100.0,) * dims  # no centre is redrawn, as decode_creeps assumes
    per = words_per_creep(dims)
    words = np.random.RandomState(9)._bit_generator.random_raw(200 * per)
    got = decode_creeps(words.reshape(200, per), 3.0, 42.0, 12.0, dims)
    assert got == CreepSource(9, 3.0, 45.0, 12.0, dims).draw_at(200, far)


@pytest.mark.parametrize("dims", [1, 2, 3])
def test_draw_one_keeps_the_stream_through_redraws_and_other_draws(dims):
    # draw_one reads creeps decoded ahead; a spawn on the player (forced by standing
    # where the next creep lands) and the other kinds of draw must keep PLE's stream.
    far = (-100.0,) * dims
    source = CreepSource(3, 3.0, 45.0, 12.0, dims)
    reference = CreepSource(3, 3.0, 45.0, 12.0, dims)
    redrawn = 0
    for t in range(300):
        player = far
        if t % 5 == 0:  # stand on the creep about to land: PLE redraws its centre
            player = tuple(copy.deepcopy(reference).draw_at(1, far)[0][1 : 1 + dims])
        got = source.draw_at(2, player) if t % 37 == 0 else [source.draw_one(player)]
        want = reference.draw_at(len(got), player)
        assert got == want, t
        redrawn += player != far and got[0][1 : 1 + dims] != player
    assert redrawn == 60
