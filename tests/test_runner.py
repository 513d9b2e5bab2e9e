"""The batch runner: same seed, same result; per-step records add up."""

import numpy as np
import pytest

from shepherd.env import Rules, WaterWorldVectorEnv
from shepherd.baselines import RandomAgent
from shepherd.runner import run_batch
from shepherd.shepherd import MultiShepherd, Shepherd


def test_same_seed_same_trace_and_learning_beats_chance():
    rules = Rules(num_creeps=8)
    traces = []
    for _ in range(2):
        env = WaterWorldVectorEnv(2, num_creeps=8, continuous=True)
        agent = Shepherd(7, rules, 2, rng=[np.random.default_rng(s) for s in (0, 1)])
        traces.append(run_batch(agent, env, [0, 1], 6000))
    np.testing.assert_array_equal(traces[0].reward, traces[1].reward)
    chance = run_batch(RandomAgent(2, rng=0), WaterWorldVectorEnv(2, num_creeps=8, continuous=True),
                       [0, 1], 6000)
    learned = int(traces[0].green.sum()) - int(traces[0].red.sum())
    # random nets about 0 (+-20 here); a Shepherd N7 already nets about +50 by 6,000 steps
    assert learned > int(chance.green.sum()) - int(chance.red.sum()) + 25


def test_runner_refuses_a_terminating_env():
    env = WaterWorldVectorEnv(1, num_creeps=8)
    with pytest.raises(ValueError, match="continuous"):
        run_batch(MultiShepherd.of([3], Rules(num_creeps=8)), env, [0], 10)
