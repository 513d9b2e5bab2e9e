"""A stand-in `ple` package over the literal transcription, to test the adapter's plumbing
(key codes, getGameState, reset_game, sprite reading, screens) where the real PLE is absent.

Screens are set up and drawn as PLE's source does (`PLE.__init__`, `PyGameWrapper._setup`
and `getScreenRGB`, `WaterWorld.step`): PLE's constructor calls `display.set_mode((1, 1),
NOFRAME)`, then the game's `_setup` sets `game.screen` to `display.set_mode((W, H), 0, 32)`,
pygame's one display; each step played fills it white and blits the player's sprite at its
rect's centre and each creep's at its rect (real `pygame.Rect`s, so the installed pygame's
rounding); a finished game's `act` draws nothing; `getScreenRGB` reads the display.
"""

import sys
import types

import numpy as np
import pygame
from ple_mimic import MimicWaterWorld

KEYS = [119, 97, 100, 115, None]  # K_w, K_a, K_d, K_s, NOOP
# the real PLE collides by the installed pygame's Rect rule (rounding from pygame 2.3 on)
RECT_RULE = "round" if tuple(pygame.version.vernum)[:2] >= (2, 3) else "trunc"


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


def _sprite(radius, color):
    """PLE's sprite: a filled circle on a black, colour-keyed 2r x 2r surface."""
    image = pygame.Surface((radius * 2, radius * 2))
    image.fill((0, 0, 0))
    image.set_colorkey((0, 0, 0))
    pygame.draw.circle(image, color, (radius, radius), radius, 0)
    return image.convert()


class WaterWorld:
    def __init__(self, width=48, height=48, num_creeps=3):
        self.config = dict(width=width, height=height, num_creeps=num_creeps)
        self.creeps = _Group(self)
        self.sim = None
        self.screen = None

    def getScore(self):
        return self.sim.score

    def getScreenDims(self):
        return self.config["width"], self.config["height"]

    def _setup(self):  # PyGameWrapper._setup
        pygame.display.init()
        self.screen = pygame.display.set_mode(self.getScreenDims(), 0, 32)

    def draw(self):
        """The end of PLE's step: fill white, the player, then the creeps on top."""
        s = self.sim
        size = 2 * s.r
        if not hasattr(self, "_sprites"):  # made once a display mode is set (convert)
            self._sprites = [
                _sprite(s.r, color) for color in ((60, 60, 140), (40, 140, 40), (150, 95, 95))
            ]
        player, good, bad = self._sprites
        self.screen.fill((255, 255, 255))
        rect = pygame.Rect(0, 0, size, size)
        rect.center = (s.px, s.py)
        self.screen.blit(player, rect.center)  # Player.draw: top-left at the rect's centre
        for c in s.creeps:
            rect = pygame.Rect(0, 0, size, size)
            rect.center = (c.x, c.y)
            self.screen.blit(good if c.good else bad, rect)  # Group.draw: at the rect


class PLE:
    def __init__(
        self, game, fps=30, force_fps=True, display_screen=False, rng=24, reward_values=None
    ):
        values = reward_values or {}
        pygame.display.init()
        pygame.display.set_mode((1, 1), pygame.NOFRAME)
        game._setup()
        game.sim = MimicWaterWorld(
            **game.config,
            fps=fps,
            seed=rng,
            rule=RECT_RULE,
            tick=values.get("tick", 0.0),
            win=values.get("win", 5.0),
        )
        self.game = game

    def getActionSet(self):
        return list(KEYS)

    def act(self, key):
        index = KEYS.index(key) if key in KEYS else 4
        if self.game.sim.game_over():
            return 0.0  # PLE's _oneStepAct: nothing happens, nothing is drawn
        reward = self.game.sim.act(index)
        self.game.draw()
        return reward

    def game_over(self):
        return self.game.sim.game_over()

    def reset_game(self):
        self.game.sim.init()

    def getGameState(self):
        s = self.game.sim
        return {
            "player_x": s.px,
            "player_y": s.py,
            "player_velocity_x": s.vx,
            "player_velocity_y": s.vy,
        }

    def getScreenRGB(self):  # PyGameWrapper.getScreenRGB: the display, whoever drew it
        return pygame.surfarray.array3d(pygame.display.get_surface()).astype(np.uint8)


def install(monkeypatch):
    """Make `import ple` and `import ple.games.waterworld` find this stand-in."""
    root = types.ModuleType("ple")
    root.PLE = PLE
    games = types.ModuleType("ple.games")
    ww = types.ModuleType("ple.games.waterworld")
    ww.WaterWorld = WaterWorld
    for name, module in (("ple", root), ("ple.games", games), ("ple.games.waterworld", ww)):
        monkeypatch.setitem(sys.modules, name, module)
