"""Report statistics against hand-computed values."""

import numpy as np
import pytest

from shepherd.report.stats import (
    bootstrap_mean_ci,
    difference_of_sums,
    moving_average,
    probability_of_improvement,
    stratified_bootstrap_ci,
)


def test_moving_average_by_hand():
    np.testing.assert_allclose(
        moving_average(np.array([1.0, 2, 3, 4, 5]), 2), [1.0, 1.5, 2.5, 3.5, 4.5]
    )
    np.testing.assert_allclose(moving_average(np.array([[0.0, 3, 6]]), 5), [[0.0, 1.5, 3.0]])


def test_probability_of_improvement_by_hand():
    # pairs of [1, 2, 3] x [2, 2]: 0, 0, 1/2, 1/2, 1, 1 -> 3 / 6
    assert probability_of_improvement([1, 2, 3], [2, 2]) == 0.5
    assert probability_of_improvement([5, 6], [1, 2, 3]) == 1.0
    assert probability_of_improvement([1], [1]) == 0.5


def test_difference_of_sums_by_hand():
    assert difference_of_sums([np.array([10.0, 14]), np.array([1.0, 3]), np.array([4.0])]) == 6.0


def test_bootstrap_interval_is_seeded_and_brackets_the_mean():
    x = np.array([[1.0], [2.0], [3.0], [10.0]])
    a = bootstrap_mean_ci(x, np.random.default_rng(7), 1000)
    b = bootstrap_mean_ci(x, np.random.default_rng(7), 1000)
    assert [v.tolist() for v in a] == [v.tolist() for v in b]
    mean, low, high = a
    assert mean[0] == 4.0 and 1.0 <= low[0] < 4.0 < high[0] <= 10.0
    constant = bootstrap_mean_ci(np.full((5, 3), 2.5), np.random.default_rng(0), 200)
    for part in constant:
        np.testing.assert_array_equal(part, 2.5)


def test_bootstrap_interval_of_two_values_is_their_range():
    # resampling [0, 1] gives means 0, 1/2, 1 with probabilities 1/4, 1/2, 1/4
    _, low, high = bootstrap_mean_ci(np.array([[0.0], [1.0]]), np.random.default_rng(1), 4000)
    assert low[0] == 0.0 and high[0] == 1.0


def test_stratified_bootstrap_of_constant_groups_is_exact():
    groups = [np.full(4, 10.0), np.full(3, 2.0), np.full(5, 3.0)]
    assert stratified_bootstrap_ci(groups, difference_of_sums, np.random.default_rng(0), 100) == (
        5.0,
        5.0,
        5.0,
    )


def test_stratified_bootstrap_resamples_within_groups():
    # group 0 is {0, 2}; group 1 is constant 1: the difference ranges over -1, 0, 1
    point, low, high = stratified_bootstrap_ci(
        [np.array([0.0, 2.0]), np.array([1.0, 1.0])],
        difference_of_sums,
        np.random.default_rng(3),
        4000,
    )
    assert (point, low, high) == (0.0, -1.0, 1.0)


def test_bad_window_is_refused():
    with pytest.raises(ValueError, match="window"):
        moving_average(np.ones(3), 0)
