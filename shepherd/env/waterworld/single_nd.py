"""One WaterWorld board of D axes in plain Python floats: PLE's per-axis rules, axis by axis.

PLE's game has two axes and `Board` transcribes it line by line. `BoardND` applies the same
rules to any D of `shepherd.env.actions.DIMS` with a loop over the axes (docs/dimensions.md):
with D = 2 it is bit-identical to `Board` (tests/env/test_dims.py), which is what makes it the
plain reference for the batched `Boards` at D = 1 and D = 3.
"""

from __future__ import annotations

import math

from shepherd.env.waterworld.rules import FRICTION, Rules
from shepherd.env.waterworld.single import BaseBoard, Board


class BoardND(BaseBoard):
    """`Board`'s rules for D axes. Creeps are lists [is_good, *centre (D), *direction (D),
    speed, jitter]; `pos` and `vel` are the player's (D,) lists, its only position: a
    `BaseBoard`, it has none of `Board`'s two-axis x, y, vx, vy.

    Wall rules per axis: the player clamps on x at `>= size - 2r` (PLE's x) and on every
    other axis at `> size - 2r` (PLE's y); creeps clamp on `> size - r` and `<= r` on
    every axis, as PLE's on both.
    """

    def __init__(self, rules: Rules, continuous: bool = False):
        self.dims = rules.dims  # any D is accepted
        super().__init__(rules, continuous)
        self._pos = list(rules.start)
        self._vel = [0.0] * rules.dims

    pos = property(lambda self: self._pos, doc="(D,) the player's position (a live list).")
    vel = property(lambda self: self._vel, doc="(D,) the player's velocity (a live list).")

    def observation(self) -> list[float]:
        """The observation as a list: [pos (D), vel (D), (is_good, centre (D)) x C]."""
        end = 1 + self.dims
        values = self._pos + self._vel
        for creep in self.creeps:
            values.append(1.0 if creep[0] else 0.0)
            values += creep[1:end]
        return values

    def _draw(self, count: int) -> list:
        return self.source.draw_at(count, self._pos)

    def _reset_player(self) -> None:
        self._pos = list(self.rules.start)
        self._vel = [0.0] * self.rules.dims

    def _move_player(self, action: int) -> None:
        dt, impulse = self.rules.dt, self._impulse[action]
        for d in range(self.dims):
            top = self._player_top[d]
            v = self._vel[d] + impulse[d]
            new = self._pos[d] + v * dt
            if (new >= top) if d == 0 else (new > top):
                self._pos[d], self._vel[d] = top, 0.0
            elif new < 0.0:
                self._pos[d], self._vel[d] = 0.0, 0.0
            else:
                self._pos[d], self._vel[d] = new, v * FRICTION

    def _collisions(self) -> list[list]:
        to_int, reach = self._to_int, 2 * self.rules.radius
        player = [to_int(p) for p in self._pos]
        return [
            c
            for c in self.creeps
            if all(abs(to_int(c[1 + d]) - p) < reach for d, p in enumerate(player))
        ]

    def _move_creeps(self) -> None:
        lo, dt, n = float(self.rules.radius), self.rules.dt, self.dims
        for c in self.creeps:
            speed, jitter = c[1 + 2 * n], c[2 + 2 * n]
            square = 0.0
            for d in range(n):
                x, dx, hi = c[1 + d], c[1 + n + d], self._creep_max[d]
                step = dx * speed * dt
                if x + step > hi:
                    x, dx = hi, -dx * (1 + 0.5 * jitter)
                elif x + step <= lo:
                    x, dx = lo, -dx * (1 + 0.5 * jitter)
                else:
                    x = x + step
                c[1 + d], c[1 + n + d] = x, dx
                square += dx * dx  # in axis order, as PLE's dx * dx + dy * dy
            norm = math.sqrt(square)
            for d in range(n):
                c[1 + n + d] /= norm


def make_board(rules: Rules, continuous: bool = False) -> BaseBoard:
    """The scalar engine for `rules`: PLE's unrolled `Board` for D = 2, else `BoardND`."""
    return (Board if rules.dims == 2 else BoardND)(rules, continuous)


def first_deal_is_dead(rules: Rules, seed: int) -> bool:
    """Whether the board that seed `seed` deals first holds no green creep.

    PLE's game is then over before any step. Continuous play re-deals it on the first step
    (PLE's `act` does nothing, then the adapter's `reset_game`); engines before that fix
    played the dead board instead, so the runs of exactly these seeds changed. Deals the
    board (one `RandomState` and C creep draws), without stepping.
    """
    board = make_board(rules)
    board.deal(seed)
    return board.over
