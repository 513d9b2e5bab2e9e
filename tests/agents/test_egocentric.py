"""The deep baselines' egocentric observation (shepherd/agents/egocentric.py): the encoding
checked by hand, the creeps' velocity estimate against the game's own creeps."""

import numpy as np
import pytest

from shepherd.agents.egocentric import (
    EgocentricObservation,
    creep_velocities,
    egocentric,
    egocentric_space,
)
from shepherd.env.waterworld.envs import WaterWorld
from shepherd.env.waterworld.rules import Rules
from shepherd.env.waterworld.spaces import waterworld_view

RULES = Rules(num_creeps=3)  # 48 x 48: speed (thrust, creeps' top speed) 12 px/s, dt 1/30 s


def test_the_encoding_by_hand():
    # the player at (20, 30) moving (12, -24) px/s; creeps in slot order: a red one 20 px
    # right, a green one 5 px up, a green one 10 left and 10 down (14.1 px away)
    obs = np.array([20, 30, 12, -24, 0, 40, 30, 1, 20, 25, 1, 10, 40], np.float64)
    seen = egocentric(waterworld_view(obs), RULES)
    expected = [
        -4 / 48, 6 / 48,  # the player's offset from the centre (24, 24), over the board
        12 / 48, -24 / 48,  # its velocity over W = 48 px/s
        1, 0 / 48, -5 / 48,  # nearest: green, 5 px up
        1, -10 / 48, 10 / 48,  # then the other green
        -1, 20 / 48, 0 / 48,  # the red one last
    ]  # fmt: skip
    assert seen.dtype == np.float32 and seen.shape == (1, 4 + 3 * 3)
    assert np.array_equal(seen[0], np.array(expected, np.float32))
    # with velocities (px/s, in slot order), each after its creep's offset, over 12 px/s
    velocity = np.array([[[6, -12], [0, 3], [-12, 24]]], np.float64)  # the last one clipped
    seen = egocentric(waterworld_view(obs), RULES, velocity)
    creeps = seen[0, 4:].reshape(3, 5)
    assert np.array_equal(creeps[:, 3:], np.array([[0, 0.25], [-1, 1], [0.5, -1]], np.float32))
    assert np.array_equal(creeps[:, :3], np.array(expected[4:], np.float32).reshape(3, 3))


def test_ties_keep_slot_order_and_boards_are_scaled_per_axis():
    rules = Rules(width=48, height=96, num_creeps=2)
    # two reds 10 px from the player, one left, one down: slot order decides
    obs = np.array([[30, 40, 0, 0, 0, 30, 50, 0, 20, 40]], np.float64)
    seen = egocentric(waterworld_view(obs), rules)[0]
    assert np.array_equal(seen[:2], np.float32([6 / 48, -8 / 96]))
    assert np.array_equal(seen[4:], np.float32([-1, 0, 10 / 96, -1, -10 / 48, 0]))


def test_velocities_follow_the_games_order_rule():
    # slot 1 (red) was caught: its replacement joined the end, the survivors moved up
    before = np.array([[1, 10, 10], [0, 20, 20], [1, 30, 30]], np.float64)
    after = np.array([[1, 10.2, 9.7], [1, 29.6, 30.1], [0, 20.1, 20.1]], np.float64)
    velocity = creep_velocities(before, after, RULES)
    assert np.allclose(velocity, [[6, -9], [-12, 3], [0, 0]])  # px/s; the new one 0


@pytest.mark.parametrize("seed", [0, 5])
def test_the_wrapper_sees_each_creeps_real_move(seed):
    # the single board's creeps are lists moved in place, so identity follows a creep:
    # the truth is each creep's move since the last step, 0 for a new one
    from shepherd.agents.baselines import GreedyVelocityAgent

    rules = Rules(num_creeps=8)
    game = WaterWorld(num_creeps=8, continuous=True)
    seen = EgocentricObservation(WaterWorld(num_creeps=8, continuous=True), rules, True)
    space = egocentric_space(rules, velocity=True)
    obs, _ = game.reset(seed=seed)
    ego, _ = seen.reset(seed=seed)
    assert np.array_equal(ego, egocentric(waterworld_view(obs), rules, np.zeros((1, 8, 2)))[0])
    agent = GreedyVelocityAgent(rules)  # it catches creeps: replacements join, boards clear
    caught = redeals = 0
    for _ in range(300):
        # each creep kept alive with its place, so no new creep can take its id
        was = {id(c): (c, c[1:3]) for c in game.board.creeps}
        action = int(agent.act(obs)[0])
        obs, _, _, _, info = game.step(action)
        ego, *_ = seen.step(action)
        caught += info["green"] + info["red"]
        truth = [
            np.subtract(c[1:3], was[id(c)][1]) / rules.dt if id(c) in was else (0.0, 0.0)
            for c in game.board.creeps
        ]
        redeals += info["redealt"]  # a new board: every creep new, so 0
        expected = egocentric(waterworld_view(obs), rules, np.array([truth]))[0]
        assert np.allclose(ego, expected, rtol=0, atol=1e-6) and space.contains(ego)
    assert caught > 5 and redeals > 0
