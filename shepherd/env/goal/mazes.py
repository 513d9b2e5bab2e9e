"""Maze maps as Gymnasium-Robotics' PointMaze reads them, and their geometry.

A map is a list of rows, row 0 the top (largest y): 1 is a wall cell, 0 a free one; "g",
"r" and "c" mark free cells that goals, starts, or both may be drawn in. As in PointMaze:
a map with no marks draws both from every free cell; with goals marked but no starts,
starts from the 0 cells (and the other way round); "c" cells join both. Each cell is 1 m
square and the map is centred on the origin, so a map of R rows and C columns spans x in
[-C/2, C/2] and y in [-R/2, R/2], walls included: the box a Shepherd's grid spans.
"""

from __future__ import annotations

from collections import deque

import numpy as np

#: PointMaze's four standard maps (gymnasium_robotics.envs.maze.maps), with their episode
#: lengths (the max_episode_steps of PointMaze_<name>-v3).
MAZES = {
    "UMaze": [
        [1, 1, 1, 1, 1],
        [1, 0, 0, 0, 1],
        [1, 1, 1, 0, 1],
        [1, 0, 0, 0, 1],
        [1, 1, 1, 1, 1],
    ],
    "Open": [
        [1, 1, 1, 1, 1, 1, 1],
        [1, 0, 0, 0, 0, 0, 1],
        [1, 0, 0, 0, 0, 0, 1],
        [1, 0, 0, 0, 0, 0, 1],
        [1, 1, 1, 1, 1, 1, 1],
    ],
    "Medium": [
        [1, 1, 1, 1, 1, 1, 1, 1],
        [1, 0, 0, 1, 1, 0, 0, 1],
        [1, 0, 0, 1, 0, 0, 0, 1],
        [1, 1, 0, 0, 0, 1, 1, 1],
        [1, 0, 0, 1, 0, 0, 0, 1],
        [1, 0, 1, 0, 0, 1, 0, 1],
        [1, 0, 0, 0, 1, 0, 0, 1],
        [1, 1, 1, 1, 1, 1, 1, 1],
    ],
    "Large": [
        [1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1],
        [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 1],
        [1, 0, 1, 1, 0, 1, 0, 1, 0, 1, 0, 1],
        [1, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 1],
        [1, 0, 1, 1, 1, 1, 0, 1, 1, 1, 0, 1],
        [1, 0, 0, 1, 0, 1, 0, 0, 0, 0, 0, 1],
        [1, 1, 0, 1, 0, 1, 0, 1, 0, 1, 1, 1],
        [1, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1],
        [1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1],
    ],
}
EPISODE_STEPS = {"UMaze": 300, "Open": 300, "Medium": 600, "Large": 800}
MAZE_NAMES = tuple(MAZES)
CELL_MARKS = (0, 1, "g", "r", "c")
#: The most rows or columns a map may have (PointMaze's largest has 12): MuJoCo builds a
#: body per wall cell, and the scripted controller tabulates every pair of cells.
MAX_SIDE = 50


def check_map(maze_map) -> list[list]:
    """`maze_map` as a list of lists if it is a valid map, else ValueError naming the fault:
    rows of one length, at least 3 x 3, cells among CELL_MARKS, walls all round, and at
    least two free cells (a start away from the goal)."""
    if not isinstance(maze_map, (list, tuple)) or not maze_map:
        raise ValueError(f"maze_map must be a list of rows, got {maze_map!r}")
    rows = [list(row) if isinstance(row, (list, tuple)) else None for row in maze_map]
    if any(row is None for row in rows) or len({len(row) for row in rows}) != 1:
        raise ValueError("maze_map must be a list of rows of one length (lists of cells)")
    if not (3 <= len(rows) <= MAX_SIDE and 3 <= len(rows[0]) <= MAX_SIDE):
        raise ValueError(
            f"maze_map must be 3 x 3 to {MAX_SIDE} x {MAX_SIDE} cells, "
            f"got {len(rows)} x {len(rows[0])}"
        )
    bad = {repr(c) for row in rows for c in row if not _is_mark(c)}
    if bad:
        raise ValueError(
            f"maze_map cells must be one of 0, 1, 'g', 'r', 'c'; got {', '.join(sorted(bad))}"
        )
    border = rows[0] + rows[-1] + [row[0] for row in rows] + [row[-1] for row in rows]
    if any(c != 1 for c in border):
        raise ValueError("maze_map must have walls (1) all round its border")
    if sum(c != 1 for row in rows for c in row) < 2:
        raise ValueError("maze_map needs at least two free cells")
    return rows


def _is_mark(cell) -> bool:
    return (not isinstance(cell, bool)) and any(
        cell == m and type(cell) is type(m) for m in CELL_MARKS
    )


class MazeGeometry:
    """A checked map's walls, cells and coordinates.

    Attributes:
        walls: (R, C) bool, True at wall cells.
        low, high: (2,) the map's box corners (x, y), walls included.
        goal_cells, start_cells: (K, 2) int (row, col) cells a goal / a start may be in.
        wall_low, wall_high: (W, 2) the lower and upper (x, y) corners of each wall cell.
    """

    def __init__(self, maze_map):
        rows = check_map(maze_map)
        self.map = rows
        self.walls = np.array([[c == 1 for c in row] for row in rows])
        r, c = self.walls.shape
        self.low, self.high = np.array([-c / 2, -r / 2]), np.array([c / 2, r / 2])
        centres = self.cell_centre(np.argwhere(self.walls))  # (W, 2)
        self.wall_low, self.wall_high = centres - 0.5, centres + 0.5
        # in PointMaze's order (Maze.make_maze), so that the same draws pick the same cells
        kinds = {mark: [] for mark in ("g", "r", "c", 0)}
        for i in range(r):
            for j in range(c):
                if rows[i][j] != 1:
                    kinds[rows[i][j]].append((i, j))
        goal, start, both, empty = kinds["g"], kinds["r"], kinds["c"], kinds[0]
        if not goal and not start and not both:  # no marks: any free cell is either
            both = empty
        elif not start and not both:
            start = empty
        elif not goal and not both:
            goal = empty
        self.goal_cells, self.start_cells = np.array(goal + both), np.array(start + both)
        if not len(self.goal_cells) or not len(self.start_cells):
            raise ValueError("maze_map leaves no cell for a goal or for a start")
        starts = {tuple(cell) for cell in self.start_cells.tolist()}
        if any(starts == {tuple(cell)} for cell in self.goal_cells.tolist()):
            # the start is drawn until it is 0.5 m from the goal: it would never be
            raise ValueError("maze_map needs a start cell other than each goal cell")

    @property
    def size(self) -> tuple[float, float]:
        return tuple((self.high - self.low).tolist())

    def cell_centre(self, cells: np.ndarray) -> np.ndarray:
        """(..., 2) (row, col) -> (..., 2) (x, y) of the cells' centres."""
        cells = np.asarray(cells, np.float64)
        return np.stack([cells[..., 1] + 0.5 + self.low[0], self.high[1] - cells[..., 0] - 0.5], -1)

    def cell_of(self, xy: np.ndarray) -> np.ndarray:
        """(..., 2) (x, y) -> (..., 2) int (row, col), clipped into the map."""
        xy = np.asarray(xy, np.float64)
        col = np.floor(xy[..., 0] - self.low[0]).astype(int)
        row = np.floor(self.high[1] - xy[..., 1]).astype(int)
        r, c = self.walls.shape
        return np.stack([np.clip(row, 0, r - 1), np.clip(col, 0, c - 1)], -1)

    def touches_wall(self, xy: np.ndarray, radius: float, among=None) -> bool:
        """Whether a disc of `radius` centred at (2,) xy overlaps a wall cell (of the
        (R, C) bool `among` only, if given)."""
        low, high = self.wall_low, self.wall_high
        if among is not None:
            keep = np.asarray(among, bool)[self.walls]  # (W,), in wall_low's row-major order
            low, high = low[keep], high[keep]
        nearest = np.clip(xy, low, high)  # (W, 2), per wall cell
        return bool((((xy - nearest) ** 2).sum(axis=1) < radius**2).any())

    def draws_goals_at(self, xy: np.ndarray) -> bool:
        """Whether (2,) xy lies in a cell goals are drawn in (`goal_cells`)."""
        return bool((self.goal_cells == self.cell_of(xy)).all(axis=1).any())

    def start_reaches_goal(self) -> bool:
        """Whether some start cell has a path to a goal cell other than itself."""
        for goal in self.goal_cells.tolist():
            dist = self.distances_to(goal)
            if any(dist[tuple(cell)] > 0 for cell in self.start_cells.tolist()):
                return True
        return False

    def distances_to(self, cell) -> np.ndarray:
        """(R, C) path lengths in cells from every free cell to `cell` (4-connected through
        free cells; -1 where unreachable or a wall)."""
        r, c = self.walls.shape
        dist = np.full((r, c), -1)
        start = (int(cell[0]), int(cell[1]))
        dist[start] = 0
        queue = deque([start])
        while queue:
            i, j = queue.popleft()
            for di, dj in ((1, 0), (-1, 0), (0, 1), (0, -1)):
                n = (i + di, j + dj)
                if 0 <= n[0] < r and 0 <= n[1] < c and not self.walls[n] and dist[n] < 0:
                    dist[n] = dist[i, j] + 1
                    queue.append(n)
        return dist


def resolve_map(maze: str, maze_map=None) -> tuple[str, list[list]]:
    """(label, map) of a config's `maze` and `maze_map`: the user's map when given (label
    "custom"), else the standard map `maze` names (ValueError naming the allowed ones)."""
    if maze_map is not None:
        rows = check_map(maze_map)
        if not MazeGeometry(rows).start_reaches_goal():  # its goal and start cells too
            raise ValueError(
                "maze_map: no start cell reaches a goal cell through free cells (walls cut "
                "them apart: every episode would be lost); open a way between them"
            )
        return "custom", rows
    if maze not in MAZES:
        raise ValueError(f"maze must be one of {', '.join(MAZE_NAMES)}; got {maze!r}")
    return maze, MAZES[maze]
