"""All-goals Q-learning updates: hand-computed values, batched equals looped."""

import numpy as np
import pytest

from shepherd.agents.ids import TARGETS, init_q, td_update, td_update_run
from shepherd.agents.tables import Rule, Transitions


def tiny_q():
    """E=1 run, S=3 states, A=2 actions, K=3 Ids, distinct values."""
    q = np.arange(18, dtype=np.float64).reshape(1, 3, 2, 3) / 10.0
    return q


def test_hand_computed_max_update():
    q = tiny_q()
    # transition s=0, a=1, s'=2; alpha 0.5, gamma 0.9
    # q[s'=2] = [[1.2, 1.3, 1.4], [1.5, 1.6, 1.7]] -> max over actions [1.5, 1.6, 1.7]
    # Id 2 reached its goal: y_2 = 1; Ids 0, 1: y = 0.9 * [1.5, 1.6] = [1.35, 1.44]
    # q[0, 1] = [0.3, 0.4, 0.5] -> + 0.5 * (y - q) = [0.825, 0.92, 0.75]
    td_update(
        q, Transitions(np.array([0]), np.array([1]), np.array([2]), np.array([2])), Rule(0.5, 0.9)
    )
    np.testing.assert_allclose(q[0, 0, 1], [0.825, 0.92, 0.75])
    untouched = tiny_q()
    untouched[0, 0, 1] = q[0, 0, 1]
    np.testing.assert_array_equal(q, untouched)  # nothing else moved


def test_hand_computed_mean_and_combined_targets():
    q = tiny_q()
    one = Transitions(np.array([0]), np.array([0]), np.array([1]), np.array([1]))
    td_update(q, one, Rule(1.0, 0.5, "mean"))
    # q[s'=1] = [[0.6, 0.7, 0.8], [0.9, 1.0, 1.1]] -> mean [0.75, 0.85, 0.95]; alpha 1
    np.testing.assert_allclose(q[0, 0, 0], [0.375, 1.0, 0.475])
    q = tiny_q()
    td_update(q, one._replace(a_star=np.array([0])), Rule(1.0, 0.5, "combined"))
    np.testing.assert_allclose(q[0, 0, 0], [0.3, 1.0, 0.4])


def test_goal_reached_in_the_same_state():
    q = init_q(1, 2, 2, 2, value=0.5, dtype=np.float64)
    td_update(
        q, Transitions(np.array([1]), np.array([0]), np.array([1]), np.array([1])), Rule(0.1, 0.9)
    )
    np.testing.assert_allclose(q[0, 1, 0], [0.5 + 0.1 * (0.45 - 0.5), 0.5 + 0.1 * (1 - 0.5)])


@pytest.mark.parametrize("target", TARGETS)
def test_batched_equals_loop_of_single_updates(target):
    rng = np.random.default_rng(0)
    e, s, a, k = 6, 9, 5, 9
    q = rng.normal(size=(e, s, a, k))
    looped = q.copy()
    for _ in range(40):
        s_tm1, a_tm1, s_t = rng.integers(0, s, e), rng.integers(0, a, e), rng.integers(0, s, e)
        s_t[:3] = s_t[0]  # several runs in the same cell at once
        s_tm1[:2] = s_tm1[0]
        a_star = rng.integers(0, a, e)
        td_update(q, Transitions(s_tm1, a_tm1, s_t, s_t, a_star=a_star), Rule(0.3, 0.8, target))
        for run in range(e):
            td_update_run(
                looped[run],
                int(s_tm1[run]),
                int(a_tm1[run]),
                int(s_t[run]),
                int(s_t[run]),
                0.3,
                0.8,
                target,
                int(a_star[run]),
            )
        np.testing.assert_allclose(q, looped, rtol=0, atol=1e-12)


def test_subset_of_runs_leaves_the_others():
    rng = np.random.default_rng(1)
    q = rng.normal(size=(4, 3, 2, 3))
    before = q.copy()
    batch = Transitions(
        np.array([0, 2]),
        np.array([1, 0]),
        np.array([2, 2]),
        np.array([2, 2]),
        runs=np.array([1, 3]),
    )
    td_update(q, batch, Rule(0.5, 0.9))
    np.testing.assert_array_equal(q[[0, 2]], before[[0, 2]])
    assert not np.array_equal(q[1], before[1]) and not np.array_equal(q[3], before[3])


def test_unknown_target_is_refused():
    with pytest.raises(ValueError, match=r"target must be one of \('max', 'mean', 'combined'\)"):
        one = Transitions(np.array([0]), np.array([0]), np.array([1]), np.array([1]))
        td_update(tiny_q(), one, Rule(0.1, 0.9, "softmax"))
