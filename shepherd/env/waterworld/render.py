"""Drawing WaterWorld boards with pygame, as PLE draws them; pygame is imported lazily."""

from __future__ import annotations

import numbers

import numpy as np

from shepherd.env.waterworld.rules import Rules
from shepherd.env.waterworld.single import RECT_INT

BACKGROUND = (255, 255, 255)
PLAYER_COLOR = (60, 60, 140)
GOOD_COLOR = (40, 140, 40)
BAD_COLOR = (150, 95, 95)
RENDER_MODES = ("human", "rgb_array")


def check_render_scale(scale) -> int | None:
    """`scale` as an int if it is a positive integer (bools refused), None if None; else
    ValueError. A zoom of 0 or less would give an empty or negative frame size."""
    if scale is None:
        return None
    if isinstance(scale, bool) or not isinstance(scale, numbers.Integral) or scale < 1:
        raise ValueError(
            f"render_scale must be a positive integer or None (the default zoom), got {scale!r}"
        )
    return int(scale)


def _pygame():
    try:
        import pygame
    except ImportError as err:  # pragma: no cover - pygame is a core dependency
        raise ImportError("rendering needs pygame: python -m pip install pygame") from err
    return pygame


class Renderer:
    """Draws one board into an RGB frame, or into a window in "human" mode.

    Sprites are PLE's: a filled circle of radius r on a 2r x 2r colour-keyed square. Creeps
    are drawn centred on their position; the player is drawn with its top-left corner at
    its position (PLE blits it at its rect's centre), so it appears about (r, r) below-right
    of where it collides. The player is drawn first and the creeps on top.

    Args:
        rules: the board's constants.
        mode: "human" (a pygame window) or "rgb_array" (frames only, works headless).
        scale: integer zoom of the window or frame; default 1 for frames and a window of
            about 480 px for "human".
        fps: the window's frame rate in "human" mode.
    """

    def __init__(self, rules: Rules, mode: str, scale: int | None = None, fps: int = 30):
        if rules.dims != 2:
            raise ValueError(
                f"rendering draws PLE's two-axis board; dims={rules.dims} has no "
                f"renderer (use render_mode=None)"
            )
        if mode not in RENDER_MODES:
            raise ValueError(f"render_mode must be one of {RENDER_MODES} or None, got {mode!r}")
        self.rules, self.mode, self.fps = rules, mode, fps
        scale = check_render_scale(scale)
        default = max(1, 480 // max(rules.width, rules.height)) if mode == "human" else 1
        self.scale = default if scale is None else scale
        self._pg = None
        self._window = self._clock = None

    def _setup(self):
        pg = self._pg = _pygame()
        r = self.rules.radius
        self._sprites = {}
        for name, color in (("player", PLAYER_COLOR), ("good", GOOD_COLOR), ("bad", BAD_COLOR)):
            sprite = pg.Surface((2 * r, 2 * r))
            sprite.fill((0, 0, 0))
            sprite.set_colorkey((0, 0, 0))
            pg.draw.circle(sprite, color, (r, r), r, 0)
            self._sprites[name] = sprite
        self._canvas = pg.Surface((self.rules.width, self.rules.height))
        if self.mode == "human":
            pg.display.init()
            size = (self.rules.width * self.scale, self.rules.height * self.scale)
            self._window = pg.display.set_mode(size)
            pg.display.set_caption("shepherd WaterWorld")
            self._clock = pg.time.Clock()

    def draw(self, player: np.ndarray, good: np.ndarray, creeps: np.ndarray) -> np.ndarray | None:
        """Draw one board.

        Args:
            player: (2,) the player's position.
            good: (C,) bool creep types; creeps: (C, 2) creep centres, in group order.

        Returns:
            (H * scale, W * scale, 3) uint8 in "rgb_array" mode; None in "human" mode.
        """
        if self._pg is None:
            self._setup()
        pg, r, to_int = self._pg, self.rules.radius, RECT_INT[self.rules.collision]
        canvas = self._canvas
        canvas.fill(BACKGROUND)
        canvas.blit(self._sprites["player"], (to_int(player[0]), to_int(player[1])))
        for is_good, (x, y) in zip(good, creeps):
            sprite = self._sprites["good" if is_good else "bad"]
            canvas.blit(sprite, (to_int(x) - r, to_int(y) - r))
        surface = canvas
        if self.scale != 1:
            size = (self.rules.width * self.scale, self.rules.height * self.scale)
            surface = pg.transform.scale(canvas, size)
        if self.mode == "human":
            pg.event.pump()
            self._window.blit(surface, (0, 0))
            pg.display.flip()
            self._clock.tick(self.fps)
            return None
        return np.transpose(pg.surfarray.array3d(surface), (1, 0, 2)).copy()

    def close(self) -> None:
        if self._window is not None:
            self._pg.display.quit()
            self._window = None
