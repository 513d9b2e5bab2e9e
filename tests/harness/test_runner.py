"""The batch runner: same seed, same result; per-step records add up."""

import numpy as np
import pytest

from shepherd.agents.baselines import RandomAgent
from shepherd.agents.multi import MultiShepherd
from shepherd.agents.shepherd import Shepherd
from shepherd.env import Rules, WaterWorldVectorEnv
from shepherd.harness.runner import run_batch


@pytest.mark.slow
def test_same_seed_same_trace_and_learning_beats_chance():
    rules = Rules(num_creeps=8)
    seeds = list(range(8))
    traces = []
    for _ in range(2):
        env = WaterWorldVectorEnv(8, num_creeps=8, continuous=True)
        agent = Shepherd(7, rules, 8, rng=[np.random.default_rng(s) for s in seeds])
        traces.append(run_batch(agent, env, seeds, 12000))
    np.testing.assert_array_equal(traces[0].reward, traces[1].reward)
    chance = run_batch(
        RandomAgent(8, rng=0), WaterWorldVectorEnv(8, num_creeps=8, continuous=True), seeds, 12000
    )
    net = lambda trace: int(trace.green.sum()) - int(trace.red.sum())  # noqa: E731
    # over these 96,000 run-steps random nets 73 (sd about 50), a Shepherd N7 268
    assert net(traces[0]) > net(chance) + 120


def test_runner_refuses_a_terminating_env():
    env = WaterWorldVectorEnv(1, num_creeps=8)
    with pytest.raises(ValueError, match="continuous"):
        run_batch(MultiShepherd.of([3], Rules(num_creeps=8)), env, [0], 10)
