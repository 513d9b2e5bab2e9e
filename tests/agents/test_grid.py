"""Grid coding in any dimension."""

import numpy as np
import pytest

from shepherd.agents.grid import Grid, GridStack


def test_cells_hand_computed_2d():
    grid = Grid(5, [0, 0], [10, 10])  # the paper's Fig. 1: 5 steps per axis
    points = np.array([[1.0, 7.0], [0.0, 0.0], [10.0, 10.0], [9.99, 2.0], [-3.0, 12.0]])
    # row-major: cell = bin_x * 5 + bin_y; edges and outside points clip to the border
    np.testing.assert_array_equal(grid.cells(points), [0 * 5 + 3, 0, 24, 4 * 5 + 1, 0 * 5 + 4])
    assert grid.num_cells == 25


@pytest.mark.parametrize("dims", [1, 2, 3])
def test_any_dimension_matches_a_loop(dims):
    rng = np.random.default_rng(dims)
    grid = Grid(4, np.zeros(dims), np.arange(1, dims + 1) * 3.0)
    points = rng.uniform(-1, 10, size=(50, dims))
    want = []
    for p in points:
        index = 0
        for d in range(dims):
            b = int(np.floor((p[d] - grid.low[d]) / (grid.high[d] - grid.low[d]) * 4))
            index = index * 4 + min(max(b, 0), 3)
        want.append(index)
    np.testing.assert_array_equal(grid.cells(points), want)
    assert grid.num_cells == 4**dims
    assert grid.centres().shape == (4**dims, dims)
    np.testing.assert_array_equal(grid.cells(grid.centres()), np.arange(4**dims))


def test_stack_equals_separate_grids():
    grids = [Grid(n, [0, 0], [44, 44]) for n in (3, 7, 23, 90)]
    points = np.random.default_rng(0).uniform(-2, 47, size=(6, 9, 2))
    points[0, 0] = [44 / 3, 44 / 7 * 3]  # exact bin edges
    for grid, cells in zip(grids, GridStack(grids).cells(points)):
        np.testing.assert_array_equal(cells, grid.cells(points))


@pytest.mark.parametrize("bins", [0, -1, 2.5, True])
def test_impossible_resolution_is_refused(bins):
    with pytest.raises(ValueError, match="resolution"):
        Grid(bins, [0, 0], [1, 1])


def test_empty_box_is_refused():
    with pytest.raises(ValueError, match="high must exceed low"):
        Grid(3, [0, 0], [1, 0])


def test_edge_grid_hand_computed():
    from shepherd.agents.grid import EdgeGrid

    grid = EdgeGrid([-12, 12], dims=2)  # per axis: v < -12 | -12 <= v < 12 | v >= 12
    points = np.array([[-20.0, -12.0], [0.0, 11.99], [12.0, 300.0], [-12.01, 12.0]])
    np.testing.assert_array_equal(grid.cells(points), [0 * 3 + 1, 1 * 3 + 1, 2 * 3 + 2, 0 + 2])
    assert grid.num_cells == 9 and grid.cells(points).dtype == np.intp
    for bad in ([], [1.0, 1.0], [3.0, -3.0], [0.0, np.inf]):
        with pytest.raises(ValueError, match="strictly increasing"):
            EdgeGrid(bad, dims=2)
