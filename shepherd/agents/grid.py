"""Grid coding: a box in D dimensions cut into N bins per axis, points to cell indices."""

from __future__ import annotations

import numpy as np

from shepherd.agents import backend
from shepherd.checks import positive_int


class Grid:
    """N bins per axis over the box [low, high] in D dimensions: N**D cells.

    Cells are numbered row-major (the last axis varies fastest). A point on the upper
    face belongs to the last bin; points outside the box are clipped to the nearest cell,
    so every point has a cell.

    Args:
        bins: N >= 1.
        low, high: (D,) box corners, high > low on every axis.
    """

    def __init__(self, bins: int, low, high):
        self.bins = positive_int("resolution (bins per axis)", bins)
        self.low = np.atleast_1d(np.asarray(low, np.float64))
        self.high = np.atleast_1d(np.asarray(high, np.float64))
        if self.low.shape != self.high.shape or self.low.ndim != 1:
            raise ValueError(
                f"low and high must be (D,) arrays of one size, got "
                f"{self.low.shape} and {self.high.shape}"
            )
        if not np.all(self.high > self.low):
            raise ValueError(
                f"high must exceed low on every axis, got low={self.low} high={self.high}"
            )
        self.dims = len(self.low)
        self.num_cells = self.bins**self.dims
        self._scale = self.bins / (self.high - self.low)
        self._place = self.bins ** np.arange(self.dims - 1, -1, -1.0)  # row-major weights

    def bin_indices(self, points: np.ndarray) -> np.ndarray:
        """(..., D) points -> (..., D) bin per axis, in 0..N-1, as floats (exact integers)."""
        scaled = points - self.low
        scaled *= self._scale
        np.floor(scaled, out=scaled)
        np.maximum(scaled, 0.0, out=scaled)
        return np.minimum(scaled, self.bins - 1, out=scaled)

    def cells(self, points: np.ndarray) -> np.ndarray:
        """(..., D) points -> (...) intp cell indices in 0..N**D - 1 (row-major)."""
        return (self.bin_indices(points) @ self._place).astype(np.intp)

    def same_box(self, other: Grid) -> bool:
        return np.array_equal(self.low, other.low) and np.array_equal(self.high, other.high)

    def centres(self) -> np.ndarray:
        """(N**D, D) the centre of every cell, in cell order."""
        axes = [
            self.low[d] + (np.arange(self.bins) + 0.5) / self._scale[d] for d in range(self.dims)
        ]
        mesh = np.meshgrid(*axes, indexing="ij")
        return np.stack([m.ravel() for m in mesh], axis=1)

    def __repr__(self) -> str:
        return f"Grid(bins={self.bins}, low={self.low.tolist()}, high={self.high.tolist()})"


class EdgeGrid:
    """Bins per axis cut at given edges, the same on every axis: len(edges) + 1 bins and
    (len(edges) + 1)**D cells, numbered row-major like `Grid`'s. For velocities, whose
    useful resolution is fine near zero and coarse at speed, which a uniform grid cannot
    be. Bin i holds edges[i - 1] <= v < edges[i]; below the first edge is bin 0.

    Args:
        edges: strictly increasing finite numbers, at least one.
        dims: D.
    """

    def __init__(self, edges, dims: int):
        edges = np.asarray(edges, np.float64)
        if (
            edges.ndim != 1
            or len(edges) == 0
            or not np.all(np.isfinite(edges))
            or not np.all(np.diff(edges) > 0)
        ):
            raise ValueError(
                f"velocity_edges must be strictly increasing finite numbers, "
                f"at least one, got {edges.tolist()}"
            )
        self.edges, self.dims = edges, positive_int("dims", dims)
        self.bins = len(edges) + 1
        self.num_cells = self.bins**self.dims
        self._place = self.bins ** np.arange(self.dims - 1, -1, -1)  # row-major weights

    def cells(self, points: np.ndarray) -> np.ndarray:
        """(..., D) points -> (...) intp cell indices in 0..bins**D - 1 (row-major)."""
        return (np.searchsorted(self.edges, points, side="right") @ self._place).astype(np.intp)

    def __repr__(self) -> str:
        return f"EdgeGrid(edges={self.edges.tolist()}, dims={self.dims})"


def tiling_grid(bins: int, low, high, shift=0.0) -> Grid:
    """The N x .. x N grid over [low, high] moved down by `shift` of a cell on every axis,
    or by shift[d] on axis d (tile coding's offset tilings, Sutton & Barto 2018, 9.5.4).

    shift 0 is `Grid(bins, low, high)` itself. A shifted grid gets one more bin per axis,
    N + 1 over [low - shift w, high + (1 - shift) w] (w the cell width), so that it covers
    the box with cells of the same width everywhere: clipping N shifted bins instead would
    make its first bin (1 - shift) w wide and its last (1 + shift) w. Its edge cells lie
    partly outside the box; the part inside is still reachable.

    Args:
        bins: N >= 1.
        low, high: (D,) the box.
        shift: in [0, 1), the fraction of a cell; or (D,) one per axis.
    """
    grid = Grid(bins, low, high)
    shifts = np.asarray(shift, np.float64)
    if (
        shifts.ndim > 1
        or shifts.size not in (1, grid.dims)
        or not np.all((shifts >= 0.0) & (shifts < 1.0))
    ):
        raise ValueError(
            f"a tiling's shift must be in [0, 1) of a cell, one for all {grid.dims} axes or "
            f"one per axis, got {shift!r}"
        )
    if not shifts.any():
        return grid
    width = (grid.high - grid.low) / grid.bins
    return Grid(grid.bins + 1, grid.low - shifts * width, grid.high + (1.0 - shifts) * width)


class GridStack:
    """Several grids on D axes (resolutions N_1..N_R, their boxes the same or shifted
    tilings of one), placing points on all in one pass.

    `cells(points)` equals `[grid.cells(points) for grid in grids]`, computed with the same
    products, in a dozen numpy calls whatever R is (`reference_cells`), or one compiled
    call (`shepherd.agents.backend.grid_cells` picks by `kernels`).
    """

    def __init__(self, grids: list[Grid], kernels: str = "numpy"):
        if not grids:
            raise ValueError("a GridStack needs at least one grid")
        first = grids[0]
        if not all(g.dims == first.dims for g in grids[1:]):
            raise ValueError("a GridStack needs grids on the same number of axes")
        self.grids, self.kernels = list(grids), kernels
        self.dims = first.dims
        self.flat_lows = np.stack([g.low for g in grids])  # (R, D)
        self._lows = self.flat_lows[:, :, None]  # (R, D, 1) to broadcast over M points
        self.flat_bins = np.array([g.bins for g in grids], np.float64)  # (R,)
        self.flat_scales = np.stack([g._scale for g in grids])  # (R, D)
        # the same, shaped to broadcast over (R, D, M) in the numpy path
        self._bins, self._scales = self.flat_bins[:, None], self.flat_scales[:, :, None]
        self._top = (self._bins - 1)[:, :, None]  # (R, 1, 1), the last bin per grid

    def cells(self, points: np.ndarray) -> list[np.ndarray]:
        """(..., D) points -> one (...) intp array of cells per grid."""
        return backend.grid_cells(self, points, self.kernels)

    def reference_cells(self, points: np.ndarray) -> list[np.ndarray]:
        """`cells` in numpy."""
        lead = points.shape[:-1]
        # the points along the last axis, (D, M): numpy's loops then run over M points,
        # not over D = 2 coordinates at a time (5x faster at 900 points)
        along = np.ascontiguousarray(points.reshape(-1, self.dims).T)
        scaled = along[None] - self._lows  # (R, D, M): Grid.cells' arithmetic, own low each
        scaled *= self._scales
        np.floor(scaled, out=scaled)
        np.maximum(scaled, 0.0, out=scaled)
        np.minimum(scaled, self._top, out=scaled)
        index = scaled[:, 0]
        for d in range(1, self.dims):
            index = index * self._bins + scaled[:, d]
        return list(index.astype(np.intp).reshape((len(self.grids),) + lead))
