"""The compiled kernels (numba) against the numpy reference: the same actions, the same
tables, bit for bit, so a run's results do not depend on whether numba is installed."""

import functools
import inspect
from types import SimpleNamespace

import numpy as np
import pytest

from shepherd.agents import backend
from shepherd.agents.execution import weighted_sum
from shepherd.agents.fast import kernels
from shepherd.agents.grid import Grid, GridStack
from shepherd.agents.ids import TARGETS, td_update
from shepherd.agents.multi import MultiShepherd
from shepherd.agents.placement import Placement
from shepherd.agents.shared_ids import OffsetIndex, shared_td_update
from shepherd.agents.shepherd import Shepherd
from shepherd.agents.tables import KernelLayout, Rule, Transitions
from shepherd.env import Rules, WaterWorldVectorEnv
from shepherd.env.waterworld.spaces import waterworld_view

pytest.importorskip("numba")


def dense(q):
    """q (E, S, A, K) as a dense table (`tables.Table`) for `backend.td_update`."""
    k, zeros = q.shape[3], np.zeros(q.shape[3], np.intp)
    layout = KernelLayout(False, 0, k, zeros, zeros, np.zeros(1, np.intp))
    return SimpleNamespace(q=q, reference=td_update, layout=lambda: layout)


def shared(q, index):
    """q (E, V, A, O) as a shared table over `index` for `backend.td_update`."""
    zeros = np.zeros(len(index.padded), np.intp)  # contexts: placement's, not the update's
    layout = KernelLayout(True, index.centre, index.bins, zeros, index.padded, index.row_starts)
    reference = functools.partial(shared_td_update, index=index)
    return SimpleNamespace(q=q, reference=reference, layout=lambda: layout)


TUNED = dict(
    priorities=[0.25, 0.5, 1.0],
    gamma=0.8,
    red_weight=-0.25,
    velocity_bins=5,
    velocity_edges=[-36, -12, 12, 36],
    shared=True,
)
AGENTS = {  # name: (dims, creeps, make(rules, runs, kernels))
    "paper multi": (2, 8, lambda r, e, k: MultiShepherd.of([3, 7, 23], r, e, 5, kernels=k)),
    "tuned multi": (
        2,
        8,
        lambda r, e, k: MultiShepherd.of([3, 7, 23], r, e, 5, kernels=k, **TUNED),
    ),
    "fine reds by green share, lexicographic": (
        2,
        8,
        lambda r, e, k: MultiShepherd.of(
            [3, 7, 23],
            r,
            e,
            5,
            kernels=k,
            mode="lexicographic",
            tolerance=0.01,
            red_weights=[0.0, -0.3, -1.0],
            red_scale="green_share",
            **TUNED,
        ),
    ),
    # weights that are not powers of 2, so the field's sums round (above, float32 values
    # scaled by powers of 2 add up exactly in float64 in any order)
    "odd weights multi": (
        2,
        8,
        lambda r, e, k: MultiShepherd.of(
            [3, 7, 23],
            r,
            e,
            5,
            priorities=[0.3, 0.7, 1.1],
            green_weight=0.9,
            red_weight=-0.35,
            velocity_bins=3,
            kernels=k,
        ),
    ),
    "dense, uniform velocity": (
        2,
        4,
        lambda r, e, k: Shepherd(5, r, e, 5, velocity_bins=3, kernels=k),
    ),
    "shared, mean, float64": (
        2,
        4,
        lambda r, e, k: Shepherd(
            4, r, e, 5, velocity_bins=3, shared=True, target="mean", dtype="float64", kernels=k
        ),
    ),
    "combined, lexicographic": (
        2,
        6,
        lambda r, e, k: MultiShepherd.of(
            [2, 5], r, e, 5, mode="lexicographic", tolerance=1e-3, target="combined", kernels=k
        ),
    ),
    "one axis, shared": (
        1,
        3,
        lambda r, e, k: MultiShepherd.of(
            [3, 9],
            r,
            e,
            5,
            shared=True,
            velocity_bins=5,
            velocity_edges=[-36, -12, 12, 36],
            kernels=k,
        ),
    ),
    "three axes, dense": (3, 4, lambda r, e, k: Shepherd(3, r, e, 5, velocity_bins=2, kernels=k)),
}


def play(name: str, kernel: str, steps: int = 250, runs: int = 3):
    """The agent's actions and Q-fields over `steps` steps of its own game, and its final
    tables (actions alone would rarely tell a last-bit difference).
    Run 0's transitions are masked out every 7th step; at step 100 the first Shepherd's
    alpha and red weight change; from step 150 it attends with weights of its own (the
    Shepherds' own path)."""
    dims, creeps, make = AGENTS[name]
    env = WaterWorldVectorEnv(runs, num_creeps=creeps, dims=dims, continuous=True)
    agent = make(env.rules, runs, kernel)
    obs, _ = env.reset(seed=3)
    actions, fields = [], []
    first = agent.shepherds[0] if isinstance(agent, MultiShepherd) else agent
    for t in range(steps):
        if t == 100:
            first.alpha, first.red_weight = 0.35, -0.6
        if t == 150:
            first.attention = np.linspace(0.5, 1.5, first.num_ids)
        a = agent.act(obs)
        next_obs, reward, *_ = env.step(a)
        valid = np.ones(runs, bool)
        valid[0] = t % 7 != 0
        agent.learn(obs, a, reward, next_obs, valid)
        actions.append(a)
        multi = isinstance(agent, MultiShepherd)
        fields.append(agent.fields(obs) if multi else agent.field(obs))
        if multi:
            fields.append(agent.combined(obs))
        obs = next_obs
    shepherds = agent.shepherds if isinstance(agent, MultiShepherd) else [agent]
    return np.array(actions), fields, [s.q for s in shepherds]


@pytest.mark.parametrize("name", AGENTS)
@pytest.mark.slow
def test_agents_act_and_learn_the_same_on_both_kernels(name):
    actions, fields, tables = play(name, "numpy")
    fast_actions, fast_fields, fast_tables = play(name, "numba")
    np.testing.assert_array_equal(fast_actions, actions)
    for field, fast_field in zip(fields, fast_fields):
        assert np.array_equal(field, fast_field)
    for q, fast_q in zip(tables, fast_tables):
        assert q.any(), "the test must learn something"
        assert np.array_equal(q, fast_q)


def test_the_field_is_summed_left_to_right():
    """weighted_sum (numpy) and add_field (numba) both add creep by creep; an order of
    the library's choosing (a BLAS product, pairwise sums) would differ in the last bits."""
    rng = np.random.default_rng(0)
    for runs, creeps in ((1, 24), (100, 24), (7, 40)):
        w = rng.normal(size=(runs, creeps)) * 10.0 ** rng.integers(-4, 5, (runs, creeps))
        q_s = rng.normal(size=(runs, creeps, 5)).astype(np.float32)
        looped = np.full((runs, 5), -0.0)
        for c in range(creeps):
            looped = looped + w[:, c, None] * q_s[:, c].astype(np.float64)
        assert np.array_equal(weighted_sum(w, q_s), looped)
        out = kernels.empty_field(runs, 5)
        q = q_s.transpose(0, 2, 1)[:, None]  # (E, 1, A, C): row 0, column c
        cols = np.broadcast_to(np.arange(creeps), (runs, creeps)).copy()
        kernels.add_field(out, np.ascontiguousarray(q), np.zeros(runs, np.intp), cols, w, 1.0)
        assert np.array_equal(out, looped)
        reversed_sum = (w[:, ::-1, None] * q_s[:, ::-1]).sum(axis=1)
        assert not np.array_equal(reversed_sum, looped)  # the data tells orders apart


@pytest.mark.parametrize("target", TARGETS)
@pytest.mark.parametrize("dtype", [np.float32, np.float64])
@pytest.mark.slow
def test_td_update_kernel_equals_numpy(target, dtype):
    rng = np.random.default_rng(1)
    runs, states, ids = 6, 12, 9
    q = rng.normal(size=(runs, states, 5, ids)).astype(dtype)
    fast = q.copy()
    for which in (np.arange(runs), np.array([4]), np.array([0, 2, 5])):
        s, a, s2 = (rng.integers(0, n, len(which)) for n in (states, 5, states))
        s[0] = s2[0]  # s == s': the bootstrap is read before the write
        goal, a_star = rng.integers(0, ids, len(which)), rng.integers(0, 5, len(which))
        a_star = a_star if target == "combined" else None
        batch = Transitions(s, a, s2, goal, runs=which, a_star=a_star)
        rule = Rule(0.3, 0.8, target)
        backend.td_update(dense(q), batch, rule, "numpy")
        backend.td_update(dense(fast), batch, rule, "numba")
        assert np.array_equal(q, fast)


@pytest.mark.parametrize("target", TARGETS)
def test_shared_td_update_kernel_equals_numpy(target):
    rng = np.random.default_rng(2)
    index = OffsetIndex(Grid(4, [0, 0], [44, 44]))
    runs, contexts = 5, 9 * 3
    q = rng.normal(size=(runs, contexts, 5, index.num_offsets)).astype(np.float32)
    fast = q.copy()
    for which in (np.arange(runs), np.array([3])):
        cell, next_cell = rng.integers(0, 16, len(which)), rng.integers(0, 16, len(which))
        vel, next_vel = rng.integers(0, contexts, len(which)), rng.integers(0, contexts, len(which))
        next_vel[0], next_cell[0] = vel[0], cell[0]  # the same row: reads before writes
        a, a_star = rng.integers(0, 5, len(which)), rng.integers(0, 5, len(which))
        a_star = a_star if target == "combined" else None
        batch = Transitions(vel, a, next_vel, next_cell, cell, which, a_star)
        rule = Rule(0.2, 0.9, target)
        backend.td_update(shared(q, index), batch, rule, "numpy")
        backend.td_update(shared(fast, index), batch, rule, "numba")
        assert np.array_equal(q, fast)


def test_grid_stack_kernel_places_points_like_the_grids():
    grids = [Grid(n, [0, 0], [44, 44]) for n in (3, 7, 23)]
    rng = np.random.default_rng(3)
    edges = np.array([k * 44 / n for n in (3, 7, 23) for k in range(n + 1)])
    points = np.concatenate(
        [
            rng.uniform(-5, 50, (200, 2)),
            np.stack([edges, edges[::-1]], axis=1),
            np.nextafter(np.stack([edges, edges], axis=1), -np.inf),
        ]
    )
    points = points.reshape(-1, 4, 2)
    want = [g.cells(points) for g in grids]
    for kernel in ("numpy", "numba"):
        for got, cells in zip(GridStack(grids, kernel).cells(points), want):
            np.testing.assert_array_equal(got, cells)


@pytest.mark.parametrize("name", ["paper multi", "tuned multi", "one axis, shared"])
def test_the_fused_placement_equals_each_shepherds_own(name):
    dims, creeps, make = AGENTS[name]
    env = WaterWorldVectorEnv(4, num_creeps=creeps, dims=dims, continuous=True)
    agent = make(env.rules, 4, "numba")
    obs, _ = env.reset(seed=8)
    for _ in range(30):
        obs, *_ = env.step(np.random.default_rng(0).integers(0, env.rules.num_actions, 4))
    rows, cells, cols, weights = agent.execution.fused.index(Placement(waterworld_view(obs, dims)))
    for r, shepherd in enumerate(agent.shepherds):
        placement = Placement(waterworld_view(obs, dims))
        w, want_rows, want_cols = shepherd.field_index(placement)
        np.testing.assert_array_equal(rows[r], want_rows)
        np.testing.assert_array_equal(cells[r], placement.cells(shepherd.grid)[:, 0])
        np.testing.assert_array_equal(cols[r], want_cols)
        np.testing.assert_array_equal(weights[r], w)


def test_kernels_are_chosen_by_name_or_environment(monkeypatch):
    rules = Rules(num_creeps=3)
    assert Shepherd(3, rules, kernels="numpy").kernels == "numpy"
    monkeypatch.setenv("SHEPHERD_KERNELS", "numpy")
    assert Shepherd(3, rules).kernels == "numpy"
    monkeypatch.setenv("SHEPHERD_KERNELS", "numba")
    assert MultiShepherd.of([3, 7], rules).kernels == "numba"
    monkeypatch.setenv("SHEPHERD_KERNELS", "cuda")
    with pytest.raises(ValueError, match=r"kernels must be one of \('numpy', 'numba'\).*'cuda'"):
        Shepherd(3, rules)
    monkeypatch.delenv("SHEPHERD_KERNELS")
    with pytest.raises(ValueError, match="kernels must be one of"):
        Shepherd(3, rules, kernels="fast")
    monkeypatch.setattr(backend, "numba", None)  # as without the fast extra
    assert Shepherd(3, rules).kernels == "numpy"
    with pytest.raises(ValueError, match=r"needs numba: pip install 'shepherd-rl\[fast\]'"):
        Shepherd(3, rules, kernels="numba")


def test_the_fused_stack_sees_every_assignment_it_packed_and_only_then_looks_again():
    # the stack re-reads its Shepherds only when a watched attribute was assigned: each
    # kind of assignment must reach the packed arrays before the next step's kernels
    agent = MultiShepherd.of([3, 7], Rules(num_creeps=4), 2, rng=0, kernels="numba")
    fused = agent.execution.fused
    first, second = agent.shepherds
    assert fused.alphas.tolist() == [np.float32(0.2)] * 2
    second.alpha = 0.5
    assert fused.usable and fused.alphas[1] == np.float32(0.5)
    first.red_weight = -2.0
    assert fused.refresh().fparams[0, kernels.F_RED] == -2.0
    new_q = np.ones_like(second.table.q)
    second.table.q = new_q
    assert fused.qs[1] is new_q
    first.attention = np.ones(first.num_ids)
    assert not fused.usable
    first.attention = None
    assert fused.usable
    packed = fused.fparams
    assert fused.usable and fused.fparams is packed  # nothing assigned: no repack


@pytest.mark.skipif(kernels.numba is None, reason="needs the fast extra")
def test_stacks_of_one_to_four_shepherds_share_one_compiled_signature():
    # numba types a tuple by its length: unpadded, each stack size compiled every
    # tuple kernel anew. Fillers are never read: the parity tests above run padded stacks
    from shepherd.agents.fast.fused import padded_tables

    rules = Rules(num_creeps=4)
    typed = {
        size: kernels.numba.typeof(
            padded_tables(tuple(Shepherd(3, rules, 2).table.q for _ in range(size)))
        )
        for size in (1, 2, 3, 4, 5, 6, 8)
    }
    assert typed[1] == typed[2] == typed[3] == typed[4]
    assert typed[5] == typed[6] == typed[8] != typed[4]


def test_a_stack_looks_again_only_after_its_own_shepherds_change(monkeypatch):
    # no process-wide counter: another agent's assignments leave this stack as it was
    rules = Rules(num_creeps=4)
    agent = MultiShepherd.of([3, 7], rules, 2, rng=0, kernels="numba")
    other = MultiShepherd.of([3], rules, 2, rng=0, kernels="numba")
    fused = agent.execution.fused
    looks = []
    monkeypatch.setattr(type(fused), "_look", lambda self: looks.append(self))
    other.shepherds[0].alpha = 0.5
    other.shepherds[0].table.q = np.ones_like(other.shepherds[0].table.q)
    assert fused.usable and looks == []
    first = agent.shepherds[0]
    first.table = type(first.table)(first.grid, 1, 2, 5, 0.0, "float32")  # a new table
    assert fused.usable and looks == [fused]
    monkeypatch.undo()
    fused._look()  # watches the new table from now on
    first.table.q = np.zeros_like(first.table.q)
    assert fused.stale


def _hops_to(kernel_name: str, shepherd, monkeypatch) -> int:
    """How many calls deep `kernels.<kernel_name>` runs below the Shepherd's `learn`."""
    depth = []

    def spy(*args):  # the kernel itself is not run: its strided-argument signature
        # would compile here only (~2 s in a fresh clone); its arithmetic is tested above
        frames = inspect.stack()
        depth.append(
            next(
                i
                for i, f in enumerate(frames)
                if f.function == "learn" and f.frame.f_locals.get("self") is shepherd
            )
        )

    monkeypatch.setattr(kernels, kernel_name, spy)
    obs = WaterWorldVectorEnv(2, num_creeps=3).reset(seed=0)[0]
    shepherd.learn(obs, np.zeros(2, np.intp), np.zeros(2), obs)
    return depth[0]


def test_a_learn_step_reaches_its_kernel_in_three_calls(monkeypatch):
    rules = Rules(num_creeps=3)
    fused = Shepherd(3, rules, 2, rng=0, kernels="numba")
    assert _hops_to("td_updates", fused, monkeypatch) == 3  # learn -> execution -> stack
    alone = Shepherd(3, rules, 2, rng=0, kernels="numba")
    alone.attention = np.ones(alone.num_ids)  # not fused: the table on its own
    assert _hops_to("td_update", alone, monkeypatch) == 3  # learn -> execution -> backend
