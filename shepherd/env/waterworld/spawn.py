"""PLE's creep draw (`_add_creep`), decoded from raw MT19937 words.

PLE makes five calls on its `RandomState` per creep: `choice([0, 1])` for the type,
`uniform(lo, hi, size=2)` for the centre (repeated while it is under 1.5 px from the
player), `choice([-1, 1], 2)` for the direction, then `rand()` for the speed and `rand()`
for the jitter. On the legacy MT19937 stream these take 1 word (`word & 1`), 2 x 2 words
(a 53-bit double each), 2 words (`& 1` each) and 2 x 2 words: 11 words per creep. Decoding
the words here gives the same values bit for bit at a fraction of the cost of the five
method calls; `tests/env/test_spawn.py` checks the equivalence against the calls themselves.

On a board of D axes (docs/dimensions.md) the same five calls take `size=D`:
`uniform(lo, hi, size=D)`, `choice([-1, 1], D)` (normalised: each component +-1/sqrt(D)),
so a creep takes 1 + 2D + D + 4 = 3D + 5 words (8 for D = 1, 11 for PLE's D = 2, 14 for
D = 3), and the player-distance test is the Euclidean distance over the D axes.
"""

from __future__ import annotations

import math

import numpy as np

WORDS_PER_CREEP = 11  # D = 2; words_per_creep(dims) in general
MIN_PLAYER_DISTANCE = 1.5  # PLE redraws a centre closer than this to the player
DIAGONAL = 1.0 / math.sqrt(2.0)  # a normalised (+-1, +-1) start direction component
AHEAD = 128  # creeps `draw_one` decodes at a time, in numpy
_BUFFER = AHEAD * 14  # words drawn from the generator at a time (14: D = 3's creep)

#: A creep as the engines store it: (is_good, x, y, dir_x, dir_y, speed, jitter) for D = 2;
#: (is_good, *centre, *direction, speed, jitter), 2D + 3 values, for D axes.
CreepRow = tuple


def words_per_creep(dims: int) -> int:
    """MT19937 words one creep takes: type 1, centre 2D, direction D, speed 2, jitter 2."""
    return 3 * dims + 5


def _double(hi: int, lo: int) -> float:
    """MT19937's 53-bit double in [0, 1) from two consecutive 32-bit words."""
    return ((hi >> 5) * 67108864.0 + (lo >> 6)) / 9007199254740992.0


class CreepSource:
    """One board's random stream: `PLE(..., rng=seed)`'s `RandomState`, read as PLE would.

    Words are taken from the generator in blocks and consumed strictly in order, so the
    sequence of creeps is exactly PLE's; only the generator's own position runs ahead of
    what has been consumed, and nothing else reads it.

    `draw_one`, the batched engine's draw for a caught creep, decodes the next `AHEAD`
    creeps at once in numpy, as if none needed a redraw; the decoded creeps start at the
    word position `_at`, and taking one moves `_at` past its words. A creep that lands
    too close to the player, and every other kind of draw, drops the decoded creeps and
    reads the words one by one from `_at`, so both paths read the same stream.

    Args:
        seed: the integer PLE's `rng=` argument would get.
        lo, hi: the spawn interval, used for every axis (PLE uses the height for x too).
        top_speed: speeds are uniform in [0, top_speed).
        dims: D, the board's axes (2: PLE's game).
    """

    def __init__(self, seed: int, lo: float, hi: float, top_speed: float, dims: int = 2):
        self._bitgen = np.random.RandomState(seed)._bit_generator
        self._block = np.zeros(0, np.uint64)  # words drawn, consumed up to _at
        self._at = 0
        self._lo, self._span, self._top_speed = lo, hi - lo, top_speed
        self.dims = dims
        self._unit = 1.0 / math.sqrt(dims)  # PLE's normalise: 1 / |(+-1, ..., +-1)|
        self._per_creep = words_per_creep(dims)
        self._ahead: list[CreepRow] = []  # creeps decoded from the words at _at on
        self._ahead_at = 0

    @classmethod
    def for_rules(cls, seed: int, rules) -> CreepSource:
        """The stream of a board with `rules` (`shepherd.env.Rules`)."""
        return cls(seed, *rules.spawn_range, rules.speed, rules.dims)

    def _ensure(self, n: int) -> None:
        if self._at + n > len(self._block):
            self._block = np.concatenate(
                (self._block[self._at :], self._bitgen.random_raw(max(n, _BUFFER)))
            )
            self._at = 0

    def draw_at(self, count: int, player) -> list[CreepRow]:
        """`count` creeps drawn while the player is at `player`, D floats (any D).

        Returns:
            rows (is_good, *centre, *direction, speed, jitter), in draw order.
        """
        if self.dims == 2:
            return self.draw(count, *player)
        self._ahead = []
        player = tuple(player)
        return [self._draw_any(player) for _ in range(count)]

    def draw_one(self, player) -> CreepRow:
        """One creep drawn while the player is at `player` (D Python floats): the same row
        as `draw_at(1, player)`, from creeps decoded ahead in blocks (any D).

        Returns:
            (is_good, *centre, *direction, speed, jitter).
        """
        at, ahead = self._ahead_at, self._ahead
        if at >= len(ahead):  # none left, or dropped by another kind of draw
            self._decode_ahead()
            at, ahead = 0, self._ahead
        row = ahead[at]
        if self.dims == 2:
            px, py = player
            dx = px - row[1]
            # PLE's Euclidean test, only where the cheap box test leaves it possible
            near = (
                -MIN_PLAYER_DISTANCE < dx < MIN_PLAYER_DISTANCE
                and math.sqrt(dx**2 + (py - row[2]) ** 2) < MIN_PLAYER_DISTANCE
            )
        else:
            square = 0.0
            for p, c in zip(player, row[1 : 1 + self.dims]):  # in axis order, as PLE's
                square += (p - c) ** 2
            near = math.sqrt(square) < MIN_PLAYER_DISTANCE
        if near:  # PLE redraws the centre: read word by word
            return self.draw_at(1, player)[0]
        self._ahead_at = at + 1
        self._at += self._per_creep
        return row

    def _decode_ahead(self) -> None:
        """Decode the next AHEAD creeps from the words at `_at`, as if none were redrawn."""
        per = self._per_creep
        self._ensure(AHEAD * per)
        words = self._block[self._at : self._at + AHEAD * per].reshape(AHEAD, per)
        self._ahead = decode_creeps(words, self._lo, self._span, self._top_speed, self.dims)
        self._ahead_at = 0

    def draw(self, count: int, player_x: float, player_y: float) -> list[CreepRow]:
        """`count` creeps drawn while the player is at (player_x, player_y): PLE's D = 2
        game, unrolled (it runs for every creep caught); `draw_at` takes any D.

        Returns:
            rows (is_good, x, y, dir_x, dir_y, speed, jitter), in draw order.
        """
        if self.dims != 2:
            raise ValueError(
                f"draw() is the two-axis draw; this source has dims={self.dims}: use draw_at"
            )
        rows = []
        self._ahead = []
        lo, span, top = self._lo, self._span, self._top_speed
        px, py = float(player_x), float(player_y)
        for _ in range(count):
            self._ensure(WORDS_PER_CREEP)
            at = self._at
            t, x1, x2, y1, y2, sx, sy, v1, v2, j1, j2 = self._block[
                at : at + WORDS_PER_CREEP
            ].tolist()
            # _double inlined: this runs for every creep caught
            x = lo + span * (((x1 >> 5) * 67108864.0 + (x2 >> 6)) / 9007199254740992.0)
            y = lo + span * (((y1 >> 5) * 67108864.0 + (y2 >> 6)) / 9007199254740992.0)
            if math.sqrt((px - x) ** 2 + (py - y) ** 2) < MIN_PLAYER_DISTANCE:
                rows.append(self._draw_redrawing(px, py))
                continue
            self._at = at + WORDS_PER_CREEP
            rows.append(
                (
                    (t & 1) == 0,
                    x,
                    y,  # type index 0 is GOOD
                    DIAGONAL if sx & 1 else -DIAGONAL,
                    DIAGONAL if sy & 1 else -DIAGONAL,
                    ((v1 >> 5) * 67108864.0 + (v2 >> 6)) / 9007199254740992.0 * top,
                    ((j1 >> 5) * 67108864.0 + (j2 >> 6)) / 9007199254740992.0,
                )
            )
        return rows

    def _take(self) -> int:
        self._ahead = []
        self._ensure(1)
        self._at += 1
        return int(self._block[self._at - 1])

    def _draw_redrawing(self, player_x: float, player_y: float) -> CreepRow:
        """One creep read word by word, redrawing its centre while too close (rare)."""
        take, lo, span = self._take, self._lo, self._span
        is_good = (take() & 1) == 0
        while True:
            x = lo + span * _double(take(), take())
            y = lo + span * _double(take(), take())
            if math.sqrt((player_x - x) ** 2 + (player_y - y) ** 2) >= MIN_PLAYER_DISTANCE:
                break
        dir_x = DIAGONAL if take() & 1 else -DIAGONAL
        dir_y = DIAGONAL if take() & 1 else -DIAGONAL
        speed = _double(take(), take()) * self._top_speed
        return is_good, x, y, dir_x, dir_y, speed, _double(take(), take())

    def _draw_any(self, player: tuple) -> CreepRow:
        """One creep on a board of D axes, word by word (D = 2's fast path is `draw`)."""
        take, lo, span, dims = self._take, self._lo, self._span, self.dims
        is_good = (take() & 1) == 0
        while True:  # uniform(lo, hi, size=D), redrawn while under 1.5 px from the player
            centre = [lo + span * _double(take(), take()) for _ in range(dims)]
            square = 0.0
            for p, c in zip(player, centre):  # summed in axis order, as PLE's x then y
                square += (p - c) ** 2
            if math.sqrt(square) >= MIN_PLAYER_DISTANCE:
                break
        unit = self._unit
        direction = [unit if take() & 1 else -unit for _ in range(dims)]
        speed = _double(take(), take()) * self._top_speed
        return (is_good, *centre, *direction, speed, _double(take(), take()))


#: per D, the columns of the D + 2 doubles' first words in a creep's words: centre, speed,
#: jitter
_DOUBLE_WORDS = {d: np.r_[1 : 1 + 2 * d : 2, 1 + 3 * d, 3 + 3 * d] for d in (1, 2, 3)}


def decode_creeps(
    words: np.ndarray, lo: float, span: float, top_speed: float, dims: int = 2
) -> list[CreepRow]:
    """Creeps from rows of raw words, as `CreepSource` reads them when no centre is
    redrawn: PLE's draw in numpy, bit for bit.

    The words (< 2**32) are exact as float64, and so are `w >> k` = floor(w / 2**k) and
    every step of `_double`, so float arithmetic gives the integer code's values exactly,
    and is cheaper than numpy's uint64 -> float casts.

    Args:
        words: (Q, 3D + 5) uint64 MT19937 words, one creep per row: type, centre (2 per
            axis), direction (1 per axis), speed (2), jitter (2).

    Returns:
        Q rows (is_good, *centre, *direction, speed, jitter).
    """
    d = dims
    firsts = _DOUBLE_WORDS[d]
    w = words.astype(np.float64)
    doubles = np.floor(w.take(firsts, 1) * (1 / 32))
    doubles *= 67108864.0
    low = w.take(firsts + 1, 1)
    low *= 1 / 64
    doubles += np.floor(low, out=low)
    doubles *= 1 / 9007199254740992.0  # a power of two: the same bits as dividing
    unit = 1.0 / math.sqrt(d)
    odd = words & 1
    signs = odd[:, 1 + 2 * d : 1 + 3 * d] * (2 * unit) - unit  # exactly +-unit
    columns = [(odd[:, 0] == 0).tolist()]  # type index 0 is GOOD
    columns += (lo + span * doubles[:, :d]).T.tolist()
    columns += signs.T.tolist()
    columns += [(doubles[:, d] * top_speed).tolist(), doubles[:, d + 1].tolist()]
    return list(zip(*columns))
