"""n-step targets (`shepherd.agents.nstep`): n = 1 is the one-step agent bit for bit, the
targets are the hand-computed ones, a re-deal cuts the windows, batched equals looped and
numpy equals numba."""

import numpy as np
import pytest

from shepherd.agents.ids import td_update_n
from shepherd.agents.multi import MultiShepherd
from shepherd.agents.nstep import NStepRing, Window, powers
from shepherd.agents.placement import Placement, as_view
from shepherd.agents.shepherd import Shepherd
from shepherd.agents.tables import Rule, Transitions
from shepherd.env import Rules, WaterWorldVectorEnv
from tests.helpers import refused, tuned_multi

# the numba signatures these compile (float64 tables, stacks of 2, 3 and 6, the n-step
# ring) are theirs alone: on one worker, a fresh clone compiles each once, not twice
pytestmark = pytest.mark.xdist_group("numba_variants")

TUNED = tuned_multi()  # conf/agent/multi_3_7_23.yaml's Shepherds


def tuned(runs, rngs, kernels, **args):
    return MultiShepherd.of(
        [3, 7, 23], Rules(num_creeps=8), runs, rngs, kernels=kernels, **{**TUNED, **args}
    )


def play(agent, steps, seeds, cut_every=7, record=False):
    """Drive `agent` on its game; run 0's transitions are also cut every `cut_every` steps
    (as a re-deal would; None: never), besides the game's own re-deals. Returns the actions (T, E)
    and, with `record`, the (obs, actions, next_obs, valid) of each step."""
    env = WaterWorldVectorEnv(len(seeds), num_creeps=8, continuous=True)
    obs, _ = env.reset(seed=list(seeds))
    actions, steps_seen = [], []
    for t in range(steps):
        a = agent.act(obs)
        next_obs, r, _, _, info = env.step(a)
        valid = ~info["redealt"]
        if cut_every is not None:
            valid[0] &= t % cut_every != 0
        agent.learn(obs, a, r, next_obs, valid)
        if record:
            steps_seen.append((obs.copy(), a.copy(), next_obs.copy(), valid.copy()))
        obs = next_obs
        actions.append(a)
    return np.array(actions), steps_seen


def tables(agent):
    shepherds = agent.shepherds if isinstance(agent, MultiShepherd) else [agent]
    return [s.q for s in shepherds]


def assert_same(a, b):
    (acts_a, _), qs_a = a
    (acts_b, _), qs_b = b
    np.testing.assert_array_equal(acts_a, acts_b)
    for q_a, q_b in zip(qs_a, qs_b):
        assert q_a.any(), "the test must learn something"
        assert np.array_equal(q_a, q_b)


@pytest.mark.parametrize("kernels", ["numpy", "numba"])
def test_n_1_through_the_ring_equals_the_one_step_agent(kernels):
    """The n-step machinery (ring, windows, m-step kernels) at n = 1 gives today's
    updates bit for bit; and n_step=1, the default, does not use it at all."""
    if kernels == "numba":
        pytest.importorskip("numba")
    seeds = [3, 4]
    plain = tuned(2, 5, kernels)
    assert plain.execution.ring is None
    ringed = tuned(2, 5, kernels)
    ringed.execution.ring = NStepRing(1, 3, 2)
    assert_same(
        (play(plain, 300, seeds), tables(plain)),
        (play(ringed, 300, seeds), tables(ringed)),
    )


def test_two_and_three_step_targets_by_hand():
    gamma, alpha = 0.5, 0.5
    q = np.zeros((1, 4, 2, 3))  # (E, S, A, K): 4 states, 2 actions, 3 goals
    q[0, 3, :, 0] = [0.2, 0.4]  # goal 0's values at s_{t+m}, state 3
    q[0, 0, 1] = [0.3, 0.6, 0.0]  # the values updated: state 0, action 1
    start = q[0, 0, 1].copy()
    # 2 steps: s_{t+1} reaches goal 1, s_{t+2} goal 2, goal 0 bootstraps: 0.25 * 0.4
    two = powers(gamma, 2, np.float64)
    td_update_n(
        q,
        Transitions([0], [1], np.array([[2], [3]]), np.array([[1], [2]])),
        Rule(alpha, gamma, powers=two),
    )
    np.testing.assert_allclose(q[0, 0, 1], [0.3 + 0.5 * (0.1 - 0.3), 0.8, 0.25])
    # 3 steps: goal 2 reached at s_{t+1} (1) and again at s_{t+3}: the first reach counts;
    # goal 1 at s_{t+2} (gamma); goal 0 bootstraps at gamma^3
    q[0, 0, 1] = start
    three = powers(gamma, 3, np.float64)
    window = Transitions([0], [1], np.array([[1], [2], [3]]), np.array([[2], [1], [2]]))
    td_update_n(q, window, Rule(alpha, gamma, powers=three))
    np.testing.assert_allclose(
        q[0, 0, 1], [0.3 + 0.5 * (0.125 * 0.4 - 0.3), 0.6 + 0.5 * (0.5 - 0.6), 0.5]
    )
    # the max over horizons: 2 steps as above, s_{t+1} in state 1 this time; goal 0's
    # 1-step target 0.5 * 0.9 beats its 2-step 0.1, goal 2's 0.5 * 0.4 loses to 0.5
    q[0, 0, 1] = start
    q[0, 1, :, 0], q[0, 1, :, 2] = [0.5, 0.9], [0.2, 0.4]
    after = np.array([[1], [3]])
    td_update_n(
        q,
        Transitions([0], [1], after, np.array([[1], [2]])),
        Rule(alpha, gamma, powers=two, best=True),
    )
    np.testing.assert_allclose(q[0, 0, 1], [0.3 + 0.5 * (0.45 - 0.3), 0.8, 0.25])


def test_the_ring_updates_after_n_steps_and_a_re_deal_cuts_the_windows():
    ring = NStepRing(3, 1, 2)
    z = np.zeros((1, 2), np.intp)

    def push(valid=None):
        return [(w.runs.tolist(), w.start, w.m) for w in ring.push(z, z, z[0], z, z, valid)]

    assert push() == []  # steps 0 and 1: windows still open
    assert push() == []
    assert push() == [([0, 1], 0, 3)]  # step 2: s_3 is known, transition 0 is due
    # step 3: run 1 is re-dealt: its open transitions 1 and 2 are updated up to s_3
    # (horizons 2 and 1), transition 3 is skipped; run 0 goes on
    assert push(np.array([True, False])) == [([1], 1, 2), ([1], 2, 1), ([0], 1, 3)]
    assert push() == [([0], 2, 3)]  # step 4 (slot 0 again)
    assert push() == [([0], 3, 3)]
    assert push() == [([0, 1], 0, 3)]  # run 1: transitions 4, 5, 6: its first is due


@pytest.mark.parametrize("best", [False, True], ids=["n-step", "max over horizons"])
def test_an_agent_with_re_deals_equals_a_looped_reference(best):
    """A shared-Ids Shepherd with n = 3 against per-Id, per-run loops over its own
    trajectory, windows cut at the re-deals (the game's, and forced ones)."""
    n, gamma, alpha = 3, 0.8, 0.3
    rules = Rules(num_creeps=8)
    agent = Shepherd(
        5, rules, 2, 7, alpha=alpha, gamma=gamma, velocity_bins=3, shared=True,
        dtype="float64", kernels="numpy", n_step=n, n_step_max=best,
    )  # fmt: skip
    _, trajectory = play(agent, 200, [1, 2], cut_every=5, record=True)
    ref = Shepherd(5, rules, 2, 7, velocity_bins=3, shared=True, dtype="float64")
    q, table, k = ref.q, ref.table, ref.num_ids

    def state(obs, e):
        placement = Placement(as_view(obs, rules.dims))
        return int(ref.rows(placement)[e]), int(placement.cells(ref.grid)[e, 0])

    def update(e, history):
        """(row, cell, action) of s_t, then (row, cell) of s_{t+1..t+m}."""
        (row, cell, action), *after = history
        y = np.full(k, -np.inf)
        for h in range(1, len(after) + 1) if best else [len(after)]:
            for goal in range(k):
                reach = [i for i, (_, c) in enumerate(after[:h]) if c == goal]
                if reach:
                    g = gamma ** reach[0]
                else:
                    last_row, last_cell = after[h - 1]
                    column = table.columns(np.array([[goal]]), np.array([last_cell]))[0, 0]
                    g = gamma**h * q[e, last_row, :, column].max()
                y[goal] = max(y[goal], g)
        columns = table.columns(np.arange(k)[None], np.array([cell]))[0]
        q[e, row, action, columns] += alpha * (y - q[e, row, action, columns])

    open_ = {0: [], 1: []}  # per run: the transitions not yet updated, and their states
    for obs, actions, next_obs, valid in trajectory:
        for e in (0, 1):
            if not valid[e]:  # flush, oldest first, up to s
                states = [state(obs, e)]
                for i, (row, cell, action) in enumerate(open_[e]):
                    later = [(r, c) for r, c, _ in open_[e][i + 1 :]] + states
                    update(e, [(row, cell, action)] + later)
                open_[e] = []
                continue
            open_[e].append(state(obs, e) + (int(actions[e]),))
            if len(open_[e]) == n:
                later = [(r, c) for r, c, _ in open_[e][1:]] + [state(next_obs, e)]
                update(e, [open_[e][0]] + later)
                open_[e].pop(0)
    assert any(not v[0] for *_, v in trajectory)
    np.testing.assert_allclose(agent.q, q, rtol=1e-12, atol=1e-15)
    assert q.any()


@pytest.mark.parametrize("kernels", ["numpy", "numba"])
def test_a_run_does_not_depend_on_its_batch(kernels):
    if kernels == "numba":
        pytest.importorskip("numba")
    seeds = [11, 12, 13]
    batched = tuned(3, [np.random.default_rng(s) for s in seeds], kernels, n_step=3)
    # only the game's own re-deals, which are per run
    together, _ = play(batched, 300, seeds, cut_every=None)
    for b, seed in enumerate(seeds):
        alone = tuned(1, [np.random.default_rng(seed)], kernels, n_step=3)
        np.testing.assert_array_equal(
            play(alone, 300, [seed], cut_every=None)[0][:, 0], together[:, b]
        )
        for q_alone, q_batch in zip(tables(alone), tables(batched)):
            assert np.array_equal(q_alone[0], q_batch[b])


@pytest.mark.parametrize(
    "make",
    [
        lambda k: tuned(3, 5, k, n_step=3),
        lambda k: tuned(3, 5, k, n_step=3, n_step_max=True),
        lambda k: tuned(3, 5, k, n_step=5, target="mean", shared=False, velocity_bins=1,
                        velocity_edges=None),
        lambda k: Shepherd(
            7, Rules(num_creeps=8), 3, 5, n_step=4, n_step_max=True, velocity_bins=3, kernels=k
        ),
    ],
    ids=["tuned n3", "tuned n3 max", "dense mean n5", "one dense shepherd n4 max"],
)  # fmt: skip
def test_numpy_equals_numba(make):
    pytest.importorskip("numba")

    def run(kernels):
        agent = make(kernels)
        return play(agent, 250, [3, 4, 5]), tables(agent)

    assert_same(run("numpy"), run("numba"))


def test_numba_learns_the_same_with_attention_set():
    """With n > 1 the stack learns on the fused kernels whatever the attention (the
    field then takes the Shepherds' own path): the windows never change path mid-run."""
    pytest.importorskip("numba")
    results = []
    for kernels in ("numpy", "numba"):
        agent = tuned(2, 5, kernels, n_step=2)
        agent.shepherds[1].attention = np.linspace(0.5, 1.5, 49)
        results.append((play(agent, 200, [3, 4]), tables(agent)))
    assert_same(*results)


@pytest.mark.parametrize(
    "args,match",
    [
        (dict(n_step=0), "n_step must be a positive integer"),
        (dict(n_step=2.5), "n_step must be a positive integer"),
        (dict(n_step=2, target="combined"), "n_step > 1 needs target 'max' or 'mean'"),
    ],
)
def test_bad_n_step_is_refused(args, match):
    with pytest.raises(ValueError, match=match):
        Shepherd(3, Rules(num_creeps=8), **args)


def test_a_stack_needs_one_n_step():
    rules = Rules(num_creeps=8)
    with pytest.raises(ValueError, match="one n_step and n_step_max"):
        MultiShepherd([Shepherd(3, rules, n_step=2), Shepherd(5, rules)])


def test_window_is_what_the_ring_gathers():
    ring = NStepRing(2, 2, 3)
    rows = np.arange(6).reshape(2, 3)
    for t in range(2):
        ring.push(rows + 10 * t, rows + 100 * t, np.arange(3) + t, rows + 10 * t + 10,
                  rows + 100 * t + 100, None)  # fmt: skip
    window = Window(np.array([2]), 0, 2)
    rows_tm1, cells_tm1, actions, rows_after, reached = ring.gather(window, 1)
    assert rows_tm1.tolist() == [5] and cells_tm1.tolist() == [5] and actions.tolist() == [2]
    assert reached.tolist() == [[105], [205]] and rows_after.tolist() == [[15], [25]]


@pytest.mark.parametrize(
    "args,message",
    [
        (["agent.n_step=0"], "agent.n_step (composition N7) must be an integer >= 1"),
        (
            ["agent.n_step=2", "agent.target=combined"],
            "agent.n_step (composition N7_n2) > 1 needs agent.target max or mean",
        ),
        (["agent.n_step_max=true"], "agent.n_step_max (composition N7) needs agent.n_step > 1"),
        (
            ["experiment.compositions=[{preset: multi_3_7_23, n_step: 2.5}]"],
            "experiment.compositions[0]: n_step must be of type int (as agent.n_step), got 2.5",
        ),
    ],
)
def test_cli_refuses_a_bad_n_step(args, message, tmp_path):
    out = tmp_path / "out"
    assert message in refused("seeds=1", "steps=50", f"out={out}", *args, cwd=tmp_path)
    assert not out.exists()
