"""One WaterWorld board in plain Python floats: PLE's rules line by line.

This is the single game's engine (a numpy call costs more than a Python float operation
at this size) and the plain reference that the batched `Boards` is tested against.
"""

from __future__ import annotations

import abc
import math

from shepherd.env.waterworld.rules import FRICTION, Rules
from shepherd.env.waterworld.spawn import CreepSource


def _round_half_away(x: float) -> int:
    """pygame >= 2.3's float -> int Rect rule for x >= 0."""
    whole = math.floor(x)
    return whole + 1 if x - whole >= 0.5 else whole


#: pygame's float -> int Rect conversion of one coordinate (x >= 0), by collision rule.
RECT_INT = {"round": _round_half_away, "trunc": math.floor}


class BaseBoard(abc.ABC):
    """What every scalar board shares: the deal, the order of a step's events and the
    score. A subclass holds the player (`pos` and `vel`, its own attributes) and moves it
    and the creeps: `Board` on PLE's two axes, `shepherd.env.waterworld.single_nd.BoardND` on D.

    Attributes:
        creeps: lists [is_good, *centre (D), *direction (D), speed, jitter] in
            sprite-group order.
        score: PLE's score since the last deal; over: no green creep is left.
    """

    def __init__(self, rules: Rules, continuous: bool = False):
        self.rules = rules
        self.continuous = continuous
        self.source = CreepSource.for_rules(0, rules)
        self.creeps: list[list] = []
        self.score = 0.0
        self.over = True
        self.empty_deals = 0
        self._impulse = [tuple(row) for row in (rules.thrust * rules.speed).tolist()]
        self._player_top = rules.player_max.tolist()
        self._creep_max = rules.creep_max.tolist()
        self._to_int = RECT_INT[rules.collision]

    @property
    @abc.abstractmethod
    def pos(self) -> list[float]:
        """(D,) the player's position (its collision-rect centre)."""

    @property
    @abc.abstractmethod
    def vel(self) -> list[float]:
        """(D,) the player's velocity."""

    @abc.abstractmethod
    def observation(self) -> list[float]:
        """The observation as a list: [pos (D), vel (D), (is_good, centre (D)) x C]."""

    @abc.abstractmethod
    def _draw(self, count: int) -> list:
        """`count` creeps from this board's stream, drawn where the player is."""

    @abc.abstractmethod
    def _reset_player(self) -> None:
        """The player at the start, at rest."""

    @abc.abstractmethod
    def _move_player(self, action: int) -> None:
        """Thrust, move and clamp the player on the walls."""

    @abc.abstractmethod
    def _collisions(self) -> list[list]:
        """The creeps the player touches."""

    @abc.abstractmethod
    def _move_creeps(self) -> None:
        """Move the creeps, bouncing off the walls."""

    def deal(self, seed: int | None = None) -> None:
        """Deal a fresh board (PLE's `game.init()`); a seed restarts the RandomState."""
        rules = self.rules
        if seed is not None:
            self.source = CreepSource.for_rules(seed, rules)
        self._reset_player()
        self.score = 0.0
        rows = self._draw(rules.num_creeps)
        self.creeps = [list(row) for row in rows]
        self.over = not any(row[0] for row in rows)
        self.empty_deals += self.over

    def step(self, action: int) -> tuple[float, int, int, bool, bool]:
        """One PLE step; returns (reward, green, red, game_over, redealt).

        A board that is over before the step (only a deal leaves it so: an all-red deal) is
        not played, as PLE's `act()` does nothing after game over: without `continuous` the
        step returns (0.0, 0, 0, False, False); with it the board is re-dealt, as the PLE
        adapter's `reset_game()` calls do, and the step returns (0.0, 0, 0, True, True).
        """
        if self.over:
            if not self.continuous:
                return 0.0, 0, 0, False, False  # PLE's act() does nothing after game over
            self._deal_until_green()
            return 0.0, 0, 0, True, True
        rules = self.rules
        before = self.score
        self.score += rules.tick_reward
        self._move_player(action)
        green = red = 0
        hits = self._collisions()
        if hits:
            caught = {id(creep) for creep in hits}  # PLE kills them all, then adds in turn
            self.creeps = [c for c in self.creeps if id(c) not in caught]
            for creep in hits:
                if creep[0]:
                    green += 1
                    self.score += 1.0
                else:
                    red += 1
                    self.score += -1.0
                self.creeps.append(list(*self._draw(1)))
        game_over = bool(hits) and not any(creep[0] for creep in self.creeps)
        if game_over:
            self.score += rules.win_reward
            self.over = True
        self._move_creeps()
        reward = self.score - before
        redealt = self.continuous and game_over
        if redealt:
            self._deal_until_green()
        return reward, green, red, game_over, redealt

    def _deal_until_green(self) -> None:
        """Deal from the board's stream until a deal holds a green creep (continuous play:
        an all-red deal is over at once)."""
        self.deal()
        while self.over:
            self.deal()


class Board(BaseBoard):
    """PLE's WaterWorld state and step for one board of PLE's two axes (`BoardND` and
    `make_board` in `shepherd.env.waterworld.single_nd` for other D).

    Attributes:
        x, y, vx, vy: the player's position (its collision-rect centre) and velocity.
        creeps: lists [is_good, x, y, dir_x, dir_y, speed, jitter] in sprite-group order.
        score, over: as for `BaseBoard`.
    """

    dims = 2  # the axes this class's unrolled physics handles

    def __init__(self, rules: Rules, continuous: bool = False):
        if rules.dims != self.dims:
            raise ValueError(
                f"{type(self).__name__} plays {self.dims} axes, the rules have "
                f"dims={rules.dims}; use shepherd.env.waterworld.single_nd.make_board"
            )
        super().__init__(rules, continuous)
        self.x = self.y = self.vx = self.vy = 0.0

    @property
    def pos(self) -> list[float]:
        """(D,) the player's position, as a list."""
        return [self.x, self.y]

    @property
    def vel(self) -> list[float]:
        """(D,) the player's velocity, as a list."""
        return [self.vx, self.vy]

    def observation(self) -> list[float]:
        """The observation as a list: [x, y, vx, vy, (is_good, x, y) x C]."""
        values = [self.x, self.y, self.vx, self.vy]
        for creep in self.creeps:
            values += (1.0 if creep[0] else 0.0, creep[1], creep[2])
        return values

    def _draw(self, count: int) -> list:
        """`count` creeps from this board's stream, drawn where the player is."""
        return self.source.draw(count, self.x, self.y)

    def _reset_player(self) -> None:
        self.x, self.y = self.rules.start
        self.vx = self.vy = 0.0

    def _move_player(self, action: int) -> None:
        ix, iy = self._impulse[action]
        rules = self.rules
        top_x, top_y = self._player_top
        self.vx += ix
        self.vy += iy
        new_x = self.x + self.vx * rules.dt
        new_y = self.y + self.vy * rules.dt
        if new_x >= top_x:
            self.x, self.vx = top_x, 0.0
        elif new_x < 0.0:
            self.x, self.vx = 0.0, 0.0
        else:
            self.x, self.vx = new_x, self.vx * FRICTION
        if new_y > top_y:
            self.y, self.vy = top_y, 0.0
        elif new_y < 0.0:
            self.y, self.vy = 0.0, 0.0
        else:
            self.y, self.vy = new_y, self.vy * FRICTION

    def _collisions(self) -> list[list]:
        to_int, reach = self._to_int, 2 * self.rules.radius
        px, py = to_int(self.x), to_int(self.y)
        return [
            c
            for c in self.creeps
            if abs(to_int(c[1]) - px) < reach and abs(to_int(c[2]) - py) < reach
        ]

    def _move_creeps(self) -> None:
        lo = float(self.rules.radius)
        hi_x, hi_y = self._creep_max
        dt = self.rules.dt
        for c in self.creeps:
            _, x, y, dx, dy, speed, jitter = c
            step_x = dx * speed * dt
            step_y = dy * speed * dt
            if x + step_x > hi_x:
                x, dx = hi_x, -dx * (1 + 0.5 * jitter)
            elif x + step_x <= lo:
                x, dx = lo, -dx * (1 + 0.5 * jitter)
            else:
                x = x + step_x
            if y + step_y > hi_y:
                y, dy = hi_y, -dy * (1 + 0.5 * jitter)
            elif y + step_y <= lo:
                y, dy = lo, -dy * (1 + 0.5 * jitter)
            else:
                y = y + step_y
            norm = math.sqrt(dx * dx + dy * dy)
            c[1:5] = x, y, dx / norm, dy / norm
