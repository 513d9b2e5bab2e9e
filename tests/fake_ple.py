"""A stand-in `ple` package over the literal transcription, to test the adapter's plumbing
(key codes, getGameState, reset_game, sprite reading) where the real PLE is absent."""

import sys
import types

import numpy as np

from ple_mimic import MimicWaterWorld

KEYS = [119, 97, 100, 115, None]  # K_w, K_a, K_d, K_s, NOOP


class _Pos:
    def __init__(self, creep):
        self.x, self.y = creep.x, creep.y


class _Sprite:
    def __init__(self, creep):
        self.creep = creep
        self.TYPE = "GOOD" if creep.good else "BAD"
        self.pos = _Pos(creep)

    def __hash__(self):
        return id(self.creep)

    def __eq__(self, other):
        return self.creep is other.creep


class _Group:
    def __init__(self, game):
        self.game = game

    def sprites(self):
        return [_Sprite(c) for c in self.game.sim.creeps]


class WaterWorld:
    def __init__(self, width=48, height=48, num_creeps=3):
        self.config = dict(width=width, height=height, num_creeps=num_creeps)
        self.creeps = _Group(self)
        self.sim = None

    def getScore(self):
        return self.sim.score


class PLE:
    def __init__(self, game, fps=30, force_fps=True, display_screen=False, rng=24,
                 reward_values=None):
        values = reward_values or {}
        game.sim = MimicWaterWorld(**game.config, fps=fps, seed=rng,
                                   tick=values.get("tick", 0.0), win=values.get("win", 5.0))
        self.game = game

    def getActionSet(self):
        return list(KEYS)

    def act(self, key):
        index = KEYS.index(key) if key in KEYS else 4
        return self.game.sim.act(index)

    def game_over(self):
        return self.game.sim.game_over()

    def reset_game(self):
        self.game.sim.init()

    def getGameState(self):
        s = self.game.sim
        return {"player_x": s.px, "player_y": s.py, "player_velocity_x": s.vx,
                "player_velocity_y": s.vy}

    def getScreenRGB(self):
        s = self.game.sim
        return np.full((s.W, s.H, 3), 255, np.uint8)


def install(monkeypatch):
    """Make `import ple` and `import ple.games.waterworld` find this stand-in."""
    root = types.ModuleType("ple")
    root.PLE = PLE
    games = types.ModuleType("ple.games")
    ww = types.ModuleType("ple.games.waterworld")
    ww.WaterWorld = WaterWorld
    for name, module in (("ple", root), ("ple.games", games), ("ple.games.waterworld", ww)):
        monkeypatch.setitem(sys.modules, name, module)
