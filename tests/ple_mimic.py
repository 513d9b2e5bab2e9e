"""A slow, literal transcription of PLE's WaterWorld, used only as a test oracle.

It follows PLE's rules (docs/waterworld.md) with PLE's own structure: creep objects,
`RandomState` method calls (`choice`, `uniform`, `rand`) in PLE's order, vec2d-style
normalisation, and real `pygame.Rect`s and `pygame.sprite.spritecollide` for collisions
when the rule is the installed pygame's. It shares no code with `shepherd.env`.
"""

from __future__ import annotations

import math

import numpy as np

KEYS = [(0, -1), (-1, 0), (1, 0), (0, 1), (0, 0)]


def _rect_int(value: float, rule: str) -> int:
    if rule == "trunc":
        return int(value)
    return int(math.floor(abs(value) + 0.5)) * (1 if value >= 0 else -1)


class Creep:
    def __init__(self, good, pos, direction, speed, jitter, width, height, radius):
        self.good = good
        self.x, self.y = pos[0], pos[1]
        norm = math.sqrt(direction[0] ** 2 + direction[1] ** 2)
        self.dx, self.dy = direction[0] / norm, direction[1] / norm
        self.speed, self.jitter = speed, jitter
        self.W, self.H, self.r = width, height, radius

    def update(self, dt):
        dx = self.dx * self.speed * dt
        dy = self.dy * self.speed * dt
        if self.x + dx > self.W - self.r:
            self.x = self.W - self.r
            self.dx = -1 * self.dx * (1 + 0.5 * self.jitter)
        elif self.x + dx <= self.r:
            self.x = self.r
            self.dx = -1 * self.dx * (1 + 0.5 * self.jitter)
        else:
            self.x = self.x + dx
        if self.y + dy > self.H - self.r:
            self.y = self.H - self.r
            self.dy = -1 * self.dy * (1 + 0.5 * self.jitter)
        elif self.y + dy <= self.r:
            self.y = self.r
            self.dy = -1 * self.dy * (1 + 0.5 * self.jitter)
        else:
            self.y = self.y + dy
        norm = math.sqrt(self.dx**2 + self.dy**2)
        self.dx /= norm
        self.dy /= norm


class MimicWaterWorld:
    """PLE(WaterWorld(width, height, num_creeps), fps, rng=seed), transcribed."""

    def __init__(
        self,
        width=48,
        height=48,
        num_creeps=3,
        fps=30,
        seed=24,
        rule="round",
        tick=0.0,
        win=5.0,
        use_pygame_rects=False,
    ):
        self.W, self.H, self.N = width, height, num_creeps
        self.r = int(np.round(0.047 * width))
        self.speed = 0.25 * width
        self.dt = (1000.0 / fps) / 1000.0
        self.rng = np.random.RandomState(seed)
        self.rule, self.tick, self.win = rule, tick, win
        self.use_pygame_rects = use_pygame_rects
        self.init()

    def init(self):
        self.px, self.py = self.W / 2, self.H / 2
        self.vx = self.vy = 0.0
        self.creeps = []
        self.good_count = 0
        for _ in range(self.N):
            self._add_creep()
        self.score = 0.0
        self.last_score = 0.0

    def _add_creep(self):
        kind = self.rng.choice([0, 1])
        dist = 0.0
        while dist < 1.5:
            radius = self.r * 1.5
            pos = self.rng.uniform(radius, self.H - radius, size=2)
            dist = math.sqrt((self.px - pos[0]) ** 2 + (self.py - pos[1]) ** 2)
        direction = self.rng.choice([-1, 1], 2)
        speed = self.rng.rand() * self.speed
        jitter = self.rng.rand()
        self.creeps.append(Creep(kind == 0, pos, direction, speed, jitter, self.W, self.H, self.r))
        self.good_count += kind == 0

    def game_over(self):
        return self.good_count == 0

    def _hits(self):
        if self.use_pygame_rects:
            import pygame

            size = 2 * self.r
            player = pygame.Rect(0, 0, size, size)
            player.center = (self.px, self.py)
            hits = []
            for c in self.creeps:
                rect = pygame.Rect(0, 0, size, size)
                rect.center = (c.x, c.y)
                if player.colliderect(rect):
                    hits.append(c)
            return hits
        R = lambda v: _rect_int(v, self.rule)  # noqa: E731
        return [
            c
            for c in self.creeps
            if abs(R(self.px) - R(c.x)) < 2 * self.r and abs(R(self.py) - R(c.y)) < 2 * self.r
        ]

    def act(self, action: int) -> float:
        if self.game_over():
            return 0.0
        self.score += self.tick
        kx, ky = KEYS[action]
        self.vx += kx * self.speed if kx else 0
        self.vy += ky * self.speed if ky else 0
        new_x = self.px + self.vx * self.dt
        new_y = self.py + self.vy * self.dt
        if new_x >= self.W - self.r * 2:
            self.px, self.vx = self.W - self.r * 2, 0.0
        elif new_x < 0.0:
            self.px, self.vx = 0.0, 0.0
        else:
            self.px, self.vx = new_x, self.vx * 0.975
        if new_y > self.H - self.r * 2:
            self.py, self.vy = self.H - self.r * 2, 0.0
        elif new_y < 0.0:
            self.py, self.vy = 0.0, 0.0
        else:
            self.py, self.vy = new_y, self.vy * 0.975
        hits = self._hits()
        for c in hits:
            self.creeps.remove(c)
        for c in hits:
            self.good_count -= c.good
            self.score += 1.0 if c.good else -1.0
            self._add_creep()
        if self.good_count == 0:
            self.score += self.win
        for c in self.creeps:
            c.update(self.dt)
        reward = self.score - self.last_score
        self.last_score = self.score
        return reward

    def state(self) -> np.ndarray:
        """[x, y, vx, vy, (is_good, x, y) x C] in group order."""
        values = [self.px, self.py, self.vx, self.vy]
        for c in self.creeps:
            values += [1.0 if c.good else 0.0, c.x, c.y]
        return np.array(values, float)
