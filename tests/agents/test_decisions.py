"""Decisions that end on a cell change (shepherd/agents/decisions.py): a decision of tau steps
is learned as one step discounted gamma^(tau / unit), a run decides the same alone or in any
batch, and the compiled kernels give the numpy reference's bits."""

from dataclasses import asdict

import numpy as np
import pytest
from omegaconf import OmegaConf
from shepherd.conf import CONF_DIR

from shepherd.agents.decisions import CellDecisions
from shepherd.agents.shepherd import Shepherd
from shepherd.env.goal.vector import PointArena
from shepherd.env.view import WorldView
from shepherd.harness.factory import make_agent, make_env, world_of
from shepherd.harness.kinds import spec_of
from shepherd.harness.runner import run_batch
from shepherd.harness.schema import AgentConfig, GoalEnvConfig

# the numba signatures these compile (goal tasks' stacks) are theirs and test_nstep's and
# test_tilings' alone: on one worker, a fresh clone compiles each once, not twice
pytestmark = pytest.mark.xdist_group("numba_variants")

ARENA = PointArena(size=(2.0, 2.0), speed=0.5)  # N2: cells of 1 x 1


def view(x: float, y: float) -> WorldView:
    return WorldView(
        np.array([[x, y]]), np.zeros((1, 2)), np.array([[[1.5, 1.5]]]), np.ones((1, 1), bool)
    )


def shepherd(**kw) -> Shepherd:
    # values by hand on the numpy reference: numba's float64 kernels would compile for
    # these tests alone (test_kernels.py checks them against it)
    return Shepherd(
        2, ARENA, num_runs=1, rng=0, alpha=0.5, gamma=0.9, dtype="float64", kernels="numpy", **kw
    )


def test_a_decision_of_tau_steps_is_one_step_discounted_gamma_to_tau_over_unit():
    agent = CellDecisions(shepherd(q_init=0.2), longest=20, unit=10)
    path = [view(0.1, 0.1), view(0.4, 0.1), view(0.7, 0.1), view(1.2, 0.1)]  # leaves at 3
    for t in range(3):
        action = agent.act(path[t])
        assert action.tolist() == agent._actions.tolist()
        agent.learn(path[t], action, np.zeros(1), path[t + 1])
    by_hand = shepherd(q_init=0.2)
    by_hand.gamma = 0.9 ** (3 / 10)
    by_hand.learn(path[0], action, np.zeros(1), path[3])
    np.testing.assert_array_equal(agent.q, by_hand.q)
    assert agent.agent.gamma == 0.9  # the discount is the decision's only
    # Id 2 (the cell of (1.2, 0.1), row-major) got its cumulant 1; the others bootstrap
    # on q_init 0.2 with the decision's discount 0.9 ** (3 / 10)
    s, a = by_hand.states(path[0])[0], int(action[0])
    assert agent.q[0, s, a, 2] == pytest.approx(0.5 * 0.2 + 0.5 * 1.0)
    for k in (0, 1, 3):
        assert agent.q[0, s, a, k] == pytest.approx(0.5 * 0.2 + 0.5 * 0.9**0.3 * 0.2)


def test_a_decision_ends_after_its_longest_and_a_restart_ends_it_unlearned():
    agent = CellDecisions(shepherd(), longest=4, unit=4)
    still = view(0.5, 0.5)
    for _ in range(4):
        agent.act(still)
        agent.learn(still, agent._actions, np.zeros(1), still)
    assert agent._deciding.all() and (agent.q != 0).any()  # learned after 4 steps
    fresh = CellDecisions(shepherd(), longest=4, unit=4)
    fresh.act(still)
    fresh.learn(still, fresh._actions, np.zeros(1), view(1.5, 0.5), np.array([False]))
    assert fresh._deciding.all() and not (fresh.q != 0).any()


def maze_spec(**changes) -> dict:
    values = OmegaConf.to_container(OmegaConf.load(CONF_DIR / "agent" / "maze_multi.yaml"))
    values = {**asdict(AgentConfig()), **values, "hold": 20, "hold_until": "cell"}
    return {**spec_of({**values, "hold_unit": 10, **changes}), "name": "x"}


def play(seeds, kernels=None, steps=1500):
    env = {**asdict(GoalEnvConfig(name="pointmass")), "brake": True}
    spec = maze_spec()
    if kernels is not None:
        import os

        os.environ["SHEPHERD_KERNELS"] = kernels
    try:
        agent = make_agent(spec, world_of(env), seeds)
        return run_batch(agent, make_env(env, len(seeds)), seeds, steps)
    finally:
        if kernels is not None:
            del os.environ["SHEPHERD_KERNELS"]


def test_a_run_decides_the_same_alone_or_in_a_batch():
    alone, batch = play([5]), play([4, 5, 6])
    np.testing.assert_array_equal(alone.reward[:, 0], batch.reward[:, 1])
    np.testing.assert_array_equal(alone.success[:, 0], batch.success[:, 1])
    assert alone.green.sum() > 0  # it reached goals: the decisions were not trivial


def test_numpy_and_numba_give_the_same_bits():
    pytest.importorskip("numba")
    a, b = play([1, 2], "numpy", 1200), play([1, 2], "numba", 1200)
    for key in ("reward", "green", "reset", "success"):
        np.testing.assert_array_equal(getattr(a, key), getattr(b, key))


def test_a_step_without_a_decision_takes_the_draws_and_gives_the_same_bits(monkeypatch):
    calls = []
    original = CellDecisions.act

    def every_step(self, obs):  # the rule as first written: the inner act on every step
        self._draws_only = False
        calls.append(1)
        return original(self, obs)

    from shepherd.agents.multi import MultiShepherd

    inner, multi_act = [], MultiShepherd.act
    monkeypatch.setattr(
        MultiShepherd, "act", lambda self, obs: inner.append(1) or multi_act(self, obs)
    )
    skipping = play([5], steps=900)
    assert 0 < len(inner) < 300  # one field per decision, not one per step
    monkeypatch.setattr(CellDecisions, "act", every_step)
    acting = play([5], steps=900)
    assert len(calls) == 900
    for key in ("reward", "green", "reset", "success"):
        np.testing.assert_array_equal(getattr(skipping, key), getattr(acting, key))
