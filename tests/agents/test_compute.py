"""The compute meter splits a run's CPU time between the env and the agent, per window."""

import time

import numpy as np
import pytest

from shepherd.agents.compute import ComputeMeter


def burn(seconds: float) -> None:
    end = time.process_time() + seconds
    while time.process_time() < end:
        pass


@pytest.mark.parametrize("env_cost, agent_cost", [(0.002, 0.0), (0.0, 0.002)])
def test_each_side_gets_its_own_cpu_time(env_cost, agent_cost):
    meter = ComputeMeter(steps=25, window=10)
    meter.start()
    for _ in range(30):  # steps past the run's end are not metered
        burn(agent_cost)
        meter.env_started()
        burn(env_cost)
        meter.env_stopped()
    record = meter.record()
    env, agent = np.array(record["env_cpu_seconds"]), np.array(record["agent_cpu_seconds"])
    assert len(env) == len(agent) == 3 and meter.t == 25
    steps = np.array([10, 10, 5])
    busy, idle = (env, agent) if env_cost else (agent, env)
    np.testing.assert_allclose(busy, 0.002 * steps, rtol=0.3)
    assert (idle < 0.2 * busy).all()


def test_a_batch_shares_its_compute_between_its_runs():
    meter = ComputeMeter(steps=4, window=2)
    meter.start()
    for _ in range(4):
        meter.env_started()
        burn(0.001)
        meter.env_stopped()
    alone, shared = meter.record(), meter.record(runs=4)
    assert shared["runs_in_batch"] == 4 and shared["window"] == 2
    np.testing.assert_allclose(
        np.array(shared["env_cpu_seconds"]) * 4, alone["env_cpu_seconds"], atol=4e-6
    )
    assert set(shared["machine"]) == {"cpu", "logical_cores", "torch_threads"}
