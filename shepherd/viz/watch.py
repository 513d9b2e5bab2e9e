"""Frames of a Shepherd learning: the board beside each Shepherd's Q-field heat map (Fig. 2).

A frame is the board as PLE draws it, then one panel per Shepherd (and, for a weighted
Multi-Shepherd, one of the prioritized sum the agent acts on). A panel colours every
pixel p by max_a field(cell(p), a): the Q-field sum_k W_k Q_k(s, a) the agent would see
were the player in the cell p falls in, for the creeps, attention weights and velocity
cell of now (`Shepherd.field_map`). It draws the grid's lines, outlines the player's
state cell (the paper's per-representation dot) and draws the player and creeps on top.

Panels are drawn in the game's coordinates: a pixel's grid cell is the one its game
point falls in (points past the player's box clip to the edge cells, as creep centres
do), and the player is drawn centred on its position. The board keeps PLE's look, in
which the player's sprite sits (r, r) below-right of its position.

Colours: `cividis` (monotone in lightness, so the brightest cell is the field's largest),
scaled per panel and frame symmetrically about 0: the middle colour is a zero field,
brighter pulls the agent, darker pushes it. Every colour of a frame is in `PALETTE`
(256 colours), so a GIF holds the frames exactly.
"""

from __future__ import annotations

import numpy as np

from shepherd.agents.grid import Grid
from shepherd.agents.multi import MultiShepherd
from shepherd.agents.shepherd import Shepherd
from shepherd.env.waterworld.render import BACKGROUND, BAD_COLOR, GOOD_COLOR, PLAYER_COLOR, Renderer
from shepherd.env.waterworld.rules import Rules

GRID_COLOR = (255, 255, 255)
STATE_COLOR = (230, 0, 230)  # the player's state cell: the paper marks it with a dot
OUTLINE_COLOR = (0, 0, 0)  # a ring around sprites, so they stand out of the heat map
GAP_COLOR = (200, 200, 200)
FIXED_COLORS = tuple(
    dict.fromkeys(
        (
            BACKGROUND,
            PLAYER_COLOR,
            GOOD_COLOR,
            BAD_COLOR,
            GRID_COLOR,
            STATE_COLOR,
            OUTLINE_COLOR,
            GAP_COLOR,
        )
    )
)
HEAT_LEVELS = 256 - len(FIXED_COLORS)


def _heat_lut() -> np.ndarray:
    """(HEAT_LEVELS, 3) uint8 cividis, nudged off the fixed colours (so indices are unique)."""
    from matplotlib import colormaps

    lut = np.round(colormaps["cividis"](np.linspace(0, 1, HEAT_LEVELS))[:, :3] * 255)
    lut = lut.astype(np.uint8)
    seen = {tuple(c) for c in FIXED_COLORS}
    for i, colour in enumerate(lut):  # adjacent levels may round to one colour: nudge blue
        while tuple(colour) in seen:
            colour[2] = colour[2] + 1 if colour[2] < 255 else colour[2] - 1
        seen.add(tuple(colour))
        lut[i] = colour
    return lut


HEAT_LUT = _heat_lut()
PALETTE = np.concatenate([HEAT_LUT, np.array(FIXED_COLORS, np.uint8)])  # (256, 3) uint8


def heat_colors(values: np.ndarray) -> np.ndarray:
    """(...) field values -> (..., 3) uint8 colours, scaled by max |value| (0 -> middle)."""
    scale = np.abs(values).max() if values.size else 0.0
    unit = values / scale if scale > 0 else np.zeros(values.shape)
    levels = np.rint((unit + 1.0) / 2.0 * (HEAT_LEVELS - 1)).astype(np.intp)
    return HEAT_LUT[levels]


def pixel_points(rules: Rules, scale: int) -> np.ndarray:
    """(H s, W s, 2) the game point (x, y) at the centre of every pixel of a panel."""
    xs = (np.arange(rules.width * scale) + 0.5) / scale
    ys = (np.arange(rules.height * scale) + 0.5) / scale
    grid_x, grid_y = np.meshgrid(xs, ys)
    return np.stack([grid_x, grid_y], axis=-1)


def cell_map(grid: Grid, rules: Rules, scale: int) -> np.ndarray:
    """(H s, W s) intp: the grid cell each panel pixel falls in."""
    return grid.cells(pixel_points(rules, scale))


def line_mask(grid: Grid, cells: np.ndarray, rules: Rules, scale: int) -> np.ndarray:
    """(H s, W s) bool: the first pixel of every cell (left or top), and the first past the
    grid's box (where the player's range ends), as one-pixel lines."""
    outside = (pixel_points(rules, scale) >= grid.high).any(axis=-1)
    mask = np.zeros(cells.shape, bool)
    for edges in (cells, outside):
        mask[:, 1:] |= edges[:, 1:] != edges[:, :-1]
        mask[1:, :] |= edges[1:, :] != edges[:-1, :]
    return mask


def outline(region: np.ndarray, width: int = 1) -> np.ndarray:
    """(H, W) bool region -> its pixels within `width` of its border (the image's edge
    counts as a border, so a cell at the edge is outlined all round)."""
    inner = np.pad(region, width)
    for _ in range(width):
        shrunk = inner.copy()
        shrunk[1:] &= inner[:-1]
        shrunk[:-1] &= inner[1:]
        shrunk[:, 1:] &= inner[:, :-1]
        shrunk[:, :-1] &= inner[:, 1:]
        inner = shrunk
    return region & ~inner[width:-width, width:-width]


def draw_disc(image: np.ndarray, centre, radius: float, color, ring: float = 0.0) -> None:
    """Fill the pixels of `image` (H, W, 3) whose centres lie within `radius` of `centre`
    (x, y in pixels), in place; the outer `ring` pixels in OUTLINE_COLOR."""
    h, w = image.shape[:2]
    x0, x1 = max(0, int(centre[0] - radius)), min(w, int(centre[0] + radius) + 1)
    y0, y1 = max(0, int(centre[1] - radius)), min(h, int(centre[1] + radius) + 1)
    if x0 >= x1 or y0 >= y1:
        return
    ys, xs = np.mgrid[y0:y1, x0:x1] + 0.5
    dist = np.hypot(xs - centre[0], ys - centre[1])
    patch = image[y0:y1, x0:x1]
    patch[dist <= radius] = OUTLINE_COLOR if ring > 0 else color
    patch[dist <= radius - ring] = color


def board_frame(renderer: Renderer, obs: np.ndarray, scale: int) -> np.ndarray:
    """(obs,) one observation row -> (H s, W s, 3) uint8 board, as PLE draws it."""
    creeps = obs[4:].reshape(-1, 3)
    frame = renderer.draw(obs[:2], creeps[:, 0] > 0.5, creeps[:, 1:])
    return np.repeat(np.repeat(frame, scale, axis=0), scale, axis=1)


class FieldView:
    """Composes frames for run `run` of a Shepherd or Multi-Shepherd on boards of `rules`.

    Shepherds added to or removed from a Multi-Shepherd show up in the next frame.

    Args:
        agent: a `Shepherd` or a `MultiShepherd`.
        rules: the game's constants.
        scale: integer zoom; a panel is (H s, W s).
        run: which of the agent's E runs to show.
        combined: add the prioritized sum's panel (weighted Multi-Shepherds only).
    """

    def __init__(self, agent, rules: Rules, scale: int = 6, run: int = 0, combined: bool = True):
        if not isinstance(agent, (Shepherd, MultiShepherd)):
            raise ValueError(f"only Shepherds have a Q-field to show, got {type(agent).__name__}")
        if isinstance(scale, bool) or not isinstance(scale, int) or scale < 1:
            raise ValueError(f"scale must be a positive integer, got {scale!r}")
        self.agent, self.rules, self.scale, self.run = agent, rules, scale, run
        self.combined = combined and isinstance(agent, MultiShepherd) and agent.mode == "weighted"
        self.gap = max(2, scale)
        self._renderer = Renderer(rules, "rgb_array")
        self._maps: dict[int, tuple[Grid, np.ndarray, np.ndarray]] = {}

    @property
    def shepherds(self) -> list[Shepherd]:
        return list(getattr(self.agent, "shepherds", [self.agent]))

    def maps(self, grid: Grid) -> tuple[np.ndarray, np.ndarray]:
        """The (H s, W s) cell map and line mask of `grid`, computed once per grid."""
        entry = self._maps.get(id(grid))
        if entry is None or entry[0] is not grid:
            cells = cell_map(grid, self.rules, self.scale)
            entry = (grid, cells, line_mask(grid, cells, self.rules, self.scale))
            self._maps[id(grid)] = entry
        return entry[1], entry[2]

    def panel(
        self, values: np.ndarray, grids: list[Grid], obs: np.ndarray, lines: bool = True
    ) -> np.ndarray:
        """(H s, W s) per-pixel field values -> the panel: heat, the grid lines, the
        sprites, then each grid's state cell outlined on top (an N23 cell is smaller than
        the player). obs: (obs,) the shown run's observation."""
        image = heat_colors(values)
        if lines:
            for grid in grids:
                image[self.maps(grid)[1]] = GRID_COLOR
        s, radius = self.scale, self.rules.radius * self.scale
        ring = 1.0 if s >= 3 else 0.0
        draw_disc(image, obs[:2] * s, radius, PLAYER_COLOR, ring)  # centred: game coordinates
        for is_good, x, y in obs[4:].reshape(-1, 3):
            draw_disc(
                image, (x * s, y * s), radius, GOOD_COLOR if is_good > 0.5 else BAD_COLOR, ring
            )
        for grid in grids:
            cells = self.maps(grid)[0]
            state = grid.cells(obs[None, :2])[0]
            image[outline(cells == state, max(1, s // 3))] = STATE_COLOR
        return image

    def panels(self, obs: np.ndarray) -> list[np.ndarray]:
        """(E, obs) -> one (H s, W s, 3) uint8 panel per Shepherd (then the combined one)."""
        row, out = obs[self.run], []
        action_values = []  # (H s, W s, A) per Shepherd, for the combined panel
        for shepherd in self.shepherds:
            fmap = shepherd.field_map(obs, self.run)  # (K, A)
            cells, _ = self.maps(shepherd.grid)
            out.append(self.panel(fmap.max(axis=1)[cells], [shepherd.grid], row))
            if self.combined:
                action_values.append(fmap[cells])
        if self.combined:
            total = sum(p * v for p, v in zip(self.agent.priorities, action_values))
            # every Shepherd's state cell, but no lines: three grids' lines would clutter
            grids = [s.grid for s in self.shepherds]
            out.append(self.panel(total.max(axis=-1), grids, row, lines=False))
        return out

    def frame(self, obs: np.ndarray) -> np.ndarray:
        """(E, obs) -> (H s, W', 3) uint8: the board, then the panels, with gaps between."""
        parts = [board_frame(self._renderer, obs[self.run], self.scale)] + self.panels(obs)
        height = parts[0].shape[0]
        gap = np.empty((height, self.gap, 3), np.uint8)
        gap[:] = GAP_COLOR
        pieces = [parts[0]]
        for part in parts[1:]:
            pieces += [gap, part]
        return np.concatenate(pieces, axis=1)

    def panel_columns(self, index: int) -> slice:
        """The columns of part `index` of a frame (0 the board, 1.. the panels)."""
        width = self.rules.width * self.scale
        start = index * (width + self.gap)
        return slice(start, start + width)


def watch_run(agent, env, seed: int, steps: int, every: int, show) -> dict:
    """Play and learn as `shepherd.harness.runner.run_batch` does (one board, seed `seed`), calling
    `show` before every `every`-th step; stop early when `show` returns False.

    Drawing only reads the agent, so the run is the one run_batch would give.

    Args:
        agent: a one-run Shepherd or Multi-Shepherd; env: a one-board continuous
            `WaterWorldVectorEnv`.
        show: callable(obs (1, obs), t, totals) -> bool, e.g. a sink fed `FieldView.frame`.

    Returns:
        totals: steps played, frames shown, reward, green and red catches, boards won.
    """
    totals = {"steps": 0, "frames": 0, "reward": 0.0, "green": 0, "red": 0, "resets": 0}
    obs, _ = env.reset(seed=[seed])
    for t in range(steps):
        if t % every == 0:
            if not show(obs, t, totals):
                break
            totals["frames"] += 1
        actions = agent.act(obs)
        next_obs, reward, _, _, info = env.step(actions)
        events = env.events(info)
        agent.learn(obs, actions, reward, next_obs, ~events.reset)
        totals["steps"] += 1
        totals["reward"] += float(reward[0])
        totals["green"] += int(events.good[0])
        totals["red"] += int(events.bad[0])
        totals["resets"] += int(events.reset[0])
        obs = next_obs
    return totals
