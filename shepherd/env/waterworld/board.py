"""E WaterWorld boards stepped in lockstep with numpy, following PLE's rules to the bit
(on D = 1, 2 or 3 axes; D = 2 is PLE's game)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from shepherd.env.waterworld.rules import FRICTION, Rules
from shepherd.env.waterworld.spawn import CreepSource


@dataclass
class StepResult:
    """What one step of E boards produced; every array has shape (E,).

    `reward` is the score difference, as PLE's `act` returns it; `green` and `red` count the
    creeps caught; `game_over` is True where no green creep was left after the catches (the
    step that paid the win bonus) and, in continuous play, where the board was already over
    when the step began (an all-red deal: the step pays 0 and only re-deals it); `redealt`
    is True where continuous play dealt a new board.
    """

    reward: np.ndarray
    green: np.ndarray
    red: np.ndarray
    game_over: np.ndarray
    redealt: np.ndarray


#: The largest double below 0.5. floor(x + JUST_UNDER_HALF) is pygame >= 2.3's float ->
#: int Rect rule (half away from zero) for 0 <= x < 2**52, in two numpy calls, where
#: floor(x + 0.5) fails at x = JUST_UNDER_HALF itself (its sum rounds up to 1.0);
#: tests/env/test_engines.py checks it around every k and k + 1/2.
JUST_UNDER_HALF = 0.49999999999999994


class Boards:
    """The state of E boards and PLE's step, vectorised over boards and creeps.

    Public views (C = num_creeps, D = rules.dims axes, 2 in PLE's game):
        pos (E, D), vel (E, D): the player's position (also its collision-rect centre)
            and velocity, px and px/s.
        good (E, C) bool; cpos (E, C, D) creep centres; cdir (E, C, D) unit directions.
        key (E, C) int64: insertion stamps. A caught creep's replacement takes its slot and
            a new stamp, so PLE's sprite-group order (survivors first, replacements at the
            end) is the order of `key`, and `group_order()` gives it. Slots never move,
            which keeps respawns cheap.
        score (E,): PLE's score since the last deal; over (E,): no green creep is left.

    Internally the spatial axis comes first and the board axis last ((D, E) and (D, C, E)
    planes): numpy's inner loops then run along E, several times faster than along a
    trailing axis of D, and the player broadcasts over the creeps along a leading axis.
    Every rule is applied per axis; on axes after x the player's wall test is y's
    (docs/dimensions.md).

    Each board draws from its own legacy `numpy.random.RandomState` in PLE's call order,
    so board b is bit-identical to `PLE(WaterWorld(...), rng=seed_b)`.

    Args:
        rules: the game's constants.
        num_boards: E.
        continuous: deal a new board by itself on the step that leaves no green creep (the
            win bonus is paid on that step), dealing again at once while a deal is all red,
            so that a long life is one loop. A `deal` that comes out all red (a dead first
            deal) is re-dealt on the next step, which pays 0 and ignores its action, as PLE
            through the adapter does (`act` does nothing, then `reset_game`). Without
            `continuous` a finished board is frozen until `deal` is called, as PLE's `act`
            does nothing after game over.
    """

    def __init__(self, rules: Rules, num_boards: int, continuous: bool = False):
        self.rules = rules
        self.num_boards = e = num_boards
        self.continuous = continuous
        c, d = rules.num_creeps, rules.dims
        self.dims = d
        self._pos, self._vel = np.zeros((d, e)), np.zeros((d, e))
        self.good = np.zeros((e, c), bool)
        # One table of creep planes (4D + 1 rows, 9 for D = 2): rows centre (D), direction
        # (D), speed (D), bounce (D), jitter; bounce = -(1 + jitter/2) is a bounce's
        # direction factor; speed and bounce repeat to match the D position planes.
        self._creeps = np.zeros((4 * d + 1, c, e))
        self._cpos, self._cdir = self._creeps[0:d], self._creeps[d : 2 * d]
        self._cspeed, self._bounce = self._creeps[2 * d : 3 * d], self._creeps[3 * d : 4 * d]
        # views made once (the planes are only ever written in place): (C * E,) flat
        # position planes for gathers, (C, E) direction planes for the renormalisation
        self._cpos_flat = tuple(plane.reshape(-1) for plane in self._cpos)
        self._cdir_planes = tuple(self._cdir)
        self._table_flat = self._creeps.reshape(-1)  # a view: creep placement writes here
        self._plane = c * e  # the stride between planes of the flat table
        self._num_creeps = c
        self.key = np.zeros((e, c), np.int64)
        self._good_flat, self._key_flat = self.good.reshape(-1), self.key.reshape(-1)
        self.score = np.zeros(e)
        self.over = np.ones(e, bool)
        self.empty_deals = np.zeros(e, np.int64)  # deals that came out all red
        # continuous play: boards `deal` left all red, re-dealt on the next step. A set,
        # so the step's check is one truthiness test, not a numpy call on `over`.
        self._dead: set[int] = set()
        self.sources = [self._source(b) for b in range(e)]
        self._next_key = [0] * e
        self._greens = [0] * e  # green creeps per board, as PLE's creep_counts["GOOD"]
        self._impulse = (rules.thrust * rules.speed).T.copy()  # (D, A)
        top = rules.player_max
        self._player_top = np.repeat(top[:, None], e, 1)  # (D, E): no broadcasting
        # x clamps on new_x >= W - 2r, y (and z) on new > size - 2r: one >= test with the
        # next float up on the strict axes
        self._wall = np.repeat(np.r_[top[:1], np.nextafter(top[1:], np.inf)][:, None], e, 1)
        full = (d, c, e)
        self._creep_max = np.broadcast_to(rules.creep_max[:, None, None], full).copy()
        self._creep_min = np.full(full, float(rules.radius))
        self._dt = np.full(full, rules.dt)
        half = 0.5 if rules.collision == "round" else 0.0
        # Constants as planes, not Python floats: a scalar operand costs a numpy call
        # half a microsecond more, and these run every step.
        plane = (d, e)
        self._player_dt, self._friction = np.full(plane, rules.dt), np.full(plane, FRICTION)
        self._origin = np.zeros(plane)
        # the Rect rule as floor(pos + shift): see JUST_UNDER_HALF; floor for "trunc"
        self._rect_shift = np.full(plane, JUST_UNDER_HALF if half else 0.0)
        self._reach_low = np.full((d, 1, e), 2 * rules.radius - 1 + half)
        self._reach_high = np.full((d, 1, e), 2 * rules.radius - half)
        self._none = np.zeros(e, bool)
        # (D, C, E) scratch planes, reused every step (a fresh 16 kB array costs a malloc):
        # the collision test's, and the creep move's own, so a step's catches (a view of
        # the former when D = 1) outlive the move
        self._moved = np.empty(full)
        self._inside, self._below = np.empty(full, bool), np.empty(full, bool)
        self._bounced, self._bounced_low = np.empty(full, bool), np.empty(full, bool)

    pos = property(lambda self: self._pos.T, doc="(E, D) player positions.")
    vel = property(lambda self: self._vel.T, doc="(E, D) player velocities.")
    cpos = property(lambda self: self._cpos.transpose(2, 1, 0), doc="(E, C, D) creep centres.")
    cdir = property(lambda self: self._cdir.transpose(2, 1, 0), doc="(E, C, D) directions.")
    cspeed = property(lambda self: self._cspeed[0].T, doc="(E, C) creep speeds, px/s.")

    def group_order(self) -> np.ndarray:
        """(E, C) slot indices in PLE's sprite-group order."""
        return np.argsort(self.key, axis=1)

    def creeps_in_group_order(self) -> tuple[np.ndarray, ...]:
        """1 + D (E, C) arrays is_good, x, y (, z) with each board's creeps in PLE's
        sprite-group order."""
        e, c = self.num_boards, self.rules.num_creeps
        order = self.group_order()
        boards = np.arange(e)[:, None]
        good = self.good.ravel().take(order + boards * c)
        plane = order * e + boards  # the same creeps in the (C, E) planes
        return (good, *[axis.take(plane) for axis in self._cpos_flat])

    # ------------------------------------------------------------------ dealing
    def deal(self, boards=None, seeds=None) -> None:
        """Deal fresh boards, as PLE's `game.init()`: player to the centre, N new creeps.

        Args:
            boards: indices of the boards to deal (default: all).
            seeds: one int per dealt board to restart its RandomState (PLE's `rng=`); None
                continues each board's stream, as PLE's `reset_game()` does.
        """
        boards = range(self.num_boards) if boards is None else boards
        seeds = [None] * len(boards) if seeds is None else seeds
        for b, seed in zip(boards, seeds):
            if seed is not None:
                self.sources[b] = self._source(seed)
            self._deal(b)
            if self.continuous:
                (self._dead.add if self.over[b] else self._dead.discard)(b)

    def with_rules(self, rules: Rules) -> Boards:
        """New boards of `rules` (another number of creeps), each carrying on this one's
        random stream and insertion stamps, dealt afresh (until a deal holds a green)."""
        boards = Boards(rules, self.num_boards, self.continuous)
        boards.sources, boards._next_key = self.sources, self._next_key
        for b in range(self.num_boards):
            boards._deal_until_green(b)
        return boards

    def _source(self, seed: int) -> CreepSource:
        return CreepSource.for_rules(seed, self.rules)

    def _deal(self, b: int) -> None:
        rules = self.rules
        self._pos[:, b] = rules.start
        self._vel[:, b] = 0.0
        self.score[b] = 0.0
        rows = self.sources[b].draw_at(rules.num_creeps, rules.start)
        self._greens[b] = 0
        for slot, row in enumerate(rows):
            self._place(b, slot, row)
        self.over[b] = not self.good[b].any()
        self.empty_deals[b] += self.over[b]

    def _place(self, board: int, slot: int, row) -> None:
        """Put a freshly drawn creep (is_good, *centre, *direction, speed, jitter) in a slot
        (`_resolve_catches` inlines the same stores for PLE's two axes).

        Scalar stores into flat views: cheaper than any numpy call at one creep."""
        d, speed, jitter = self.dims, row[-2], row[-1]
        bounce = -(1 + 0.5 * jitter)
        # the slot's 4D + 1 table planes: centre, direction, speed x D, bounce x D, jitter
        self._table_flat[slot * self.num_boards + board :: self._plane] = (
            row[1:-2] + (speed,) * d + (bounce,) * d + (jitter,)
        )
        at = board * self._num_creeps + slot
        self._good_flat[at] = is_good = row[0]
        self._key_flat[at] = self._next_key[board]
        self._next_key[board] += 1
        self._greens[board] += is_good

    # ----------------------------------------------------------------- stepping
    def step(self, actions: np.ndarray) -> StepResult:
        """Advance every board by one PLE step (docs/waterworld.md, "One step, in order").

        Args:
            actions: (E,) ints in 0..2D, PLE's action-set order [up, left, right, down,
                noop] for D = 2 (`rules.action_names` for any D).
        """
        frozen = None if self.continuous or not self.over.any() else self.over.copy()
        if frozen is not None:
            saved = [a.copy() for a in (self._pos, self._vel, self._creeps)]
        before = self.score.copy()
        if self.rules.tick_reward:
            self.score += self.rules.tick_reward
        self._move_player(actions)
        caught = self._collisions()
        if frozen is not None:
            caught &= ~frozen
        dead = self._dead
        if dead:  # all-red deals are not played (PLE's act does nothing): no catches
            dead = sorted(dead)
            caught[:, dead] = False
        green, red = np.zeros((2, self.num_boards), np.int64)
        game_over, finished = self._none, ()
        caught = caught.reshape(-1).nonzero()[0]  # flatnonzero's work, a third of its cost
        if caught.size:
            game_over, finished = self._resolve_catches(caught, green, red)
        self._move_creeps()
        if frozen is not None:  # PLE's act() does nothing on a finished board
            for kept, arr in zip(saved, (self._pos, self._vel, self._creeps)):
                arr[..., frozen] = kept[..., frozen]
            self.score[frozen] = before[frozen]
        reward = self.score - before
        if finished:
            self.over[finished] = True
        if self.continuous:
            for b in finished:
                self._deal_until_green(b)
        if dead:
            game_over = self._redeal_dead(dead, reward, game_over)
        redealt = game_over if self.continuous else self._none
        return StepResult(reward, green, red, game_over, redealt.copy())

    def _deal_until_green(self, b: int) -> None:
        """Deal board b from its stream until a deal holds a green creep."""
        self._deal(b)
        while self.over[b]:  # an all-red deal is over at once: deal again
            self._deal(b)

    def _redeal_dead(
        self, dead: list[int], reward: np.ndarray, game_over: np.ndarray
    ) -> np.ndarray:
        """Re-deal the boards that began the step all red, as the PLE adapter does: PLE's
        `act` returned 0 and changed nothing, then `reset_game` deals until a green.

        The step moved their player and creeps and added the tick; every one of those
        values is dealt afresh here, and their reward is set to PLE's 0.

        Args:
            dead: the boards' indices; reward: (E,) this step's rewards, fixed in place;
            game_over: (E,) the step's game-over flags (may be shared: not written).

        Returns:
            (E,) bool game_over with the dead boards set.
        """
        self._dead.clear()
        game_over = game_over.copy()
        for b in dead:
            self._deal_until_green(b)
            reward[b] = 0.0
            game_over[b] = True
        return game_over

    def _move_player(self, actions: np.ndarray) -> None:
        """Impulse, integrate, clamp at the walls (zeroing that velocity) or apply friction."""
        vel = self._vel
        vel += self._impulse.take(actions, axis=1)
        new = vel * self._player_dt
        new += self._pos
        hit = new >= self._wall
        hit |= new < self._origin
        np.maximum(new, self._origin, out=new)
        np.minimum(new, self._player_top, out=new)
        self._pos = new
        vel *= self._friction
        vel[hit] = 0.0

    def _collisions(self) -> np.ndarray:
        """(C, E) bool: pygame's Rect overlap of player and creeps (both 2r x 2r), tested
        with the player's new position against the creeps' positions of the last step.

        The overlap is |R(creep) - R(player)| <= 2r - 1 per axis, R being the Rect rounding.
        For x >= 0, R(x) >= m exactly when x >= m - h, and R(x) <= m exactly when
        x < m + 1 - h, with h = 0.5 for rounding and 0 for truncation; those bounds are
        exact floats, so the creeps are tested in floats without rounding them.
        """
        centre = np.floor(self._pos + self._rect_shift)[:, None, :]  # (D, 1, E)
        inside, below = self._inside, self._below
        np.greater_equal(self._cpos, centre - self._reach_low, out=inside)
        inside &= np.less(self._cpos, centre + self._reach_high, out=below)
        hit = inside[0]  # a box: inside on every axis
        for d in range(1, self.dims):
            hit = hit & inside[d]
        return hit

    def _resolve_catches(self, caught: np.ndarray, green, red) -> tuple[np.ndarray, list]:
        """Score the caught creeps in group order and draw their replacements in that order.

        Args:
            caught: indices slot * E + board of the caught creeps in the (C, E) planes.

        Returns:
            (E,) bool, True on the boards left without a green creep, and those boards.
        """
        e, c = self.num_boards, self._num_creeps
        pairs = [divmod(cell, e) for cell in caught.tolist()]  # (slot, board)
        boards, keys = [board for _, board in pairs], self._key_flat
        if len(set(boards)) < len(boards):  # several on one board: in group order
            pairs.sort(key=lambda pair: (pair[1], keys[pair[1] * c + pair[0]]))
        goods, positions, score, greens = self._good_flat, self._pos.T, self.score, self._greens
        sources, place, next_key = self.sources, self._place, self._next_key
        two_axes, table, plane = self.dims == 2, self._table_flat, self._plane
        for slot, board in pairs:
            if goods[board * c + slot]:
                greens[board] -= 1
                green[board] += 1
                score[board] += 1.0
            else:
                red[board] += 1
                score[board] += -1.0
            row = sources[board].draw_one(positions[board].tolist())
            if two_axes:  # _place, inlined for PLE's game: the call costs 2% of a step
                jitter = row[6]
                bounce = -(1 + 0.5 * jitter)
                table[slot * e + board :: plane] = (
                    row[1],
                    row[2],
                    row[3],
                    row[4],
                    row[5],
                    row[5],
                    bounce,
                    bounce,
                    jitter,
                )
                at = board * c + slot
                goods[at] = is_good = row[0]
                keys[at] = next_key[board]
                next_key[board] += 1
                greens[board] += is_good
            else:
                place(board, slot, row)
        game_over = np.zeros(e, bool)
        finished = [board for board in set(boards) if not greens[board]]
        for board in finished:
            game_over[board] = True
            score[board] += self.rules.win_reward
        return game_over, finished

    def _move_creeps(self) -> None:
        """Move, clamp to [r, size - r] with a jittered bounce, renormalise the direction."""
        new = np.multiply(self._cdir, self._cspeed, out=self._moved)
        new *= self._dt
        new += self._cpos
        bounced = np.greater(new, self._creep_max, out=self._bounced)
        bounced |= np.less_equal(new, self._creep_min, out=self._bounced_low)
        np.minimum(new, self._creep_max, out=new)
        np.maximum(new, self._creep_min, out=self._cpos)
        cdir = self._cdir
        np.multiply(cdir, self._bounce, out=cdir, where=bounced)
        square = np.multiply(cdir, cdir, out=self._moved)
        norm = square[0]
        for d in range(1, self.dims):  # in axis order, as PLE's dx * dx + dy * dy
            norm += square[d]
        np.sqrt(norm, out=norm)
        for plane in self._cdir_planes:  # per plane: cheaper than broadcasting over D
            plane /= norm
