"""bench/realtime.py's loop accounting, with agents whose compute time is known."""

import importlib.util
import time
from pathlib import Path

import numpy as np

from shepherd.env import WaterWorld

BENCH = Path(__file__).resolve().parents[1] / "bench" / "realtime.py"


def load_bench():
    spec = importlib.util.spec_from_file_location("realtime_bench", BENCH)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


class BusyAgent:
    """Acts noop after busy-waiting `act_ns`; learns in no time."""

    num_runs = 1

    def __init__(self, act_ns: int):
        self.act_ns = act_ns

    def act(self, obs):
        end = time.perf_counter_ns() + self.act_ns
        while time.perf_counter_ns() < end:
            pass
        return np.array([4])

    def learn(self, *args):
        pass


def test_a_fast_agent_keeps_a_slow_rate_and_an_overrunning_one_misses_every_tick():
    bench = load_bench()
    env = WaterWorld(num_creeps=8, continuous=True)
    fast = bench.control_loop(BusyAgent(0), env, rate=200.0, seconds=0.25)
    # 200 Hz for 0.25 s: 50 ticks, run or (after a late wake-up on a busy machine) skipped
    done = len(fast["compute"])
    assert 49 <= done + fast["ticks_skipped"] <= 51 and done >= 25
    assert np.median(fast["compute"]) < 1_000_000  # act + learn far below the 5 ms period
    assert fast["elapsed_ns"] >= 0.24e9
    slow = bench.control_loop(BusyAgent(3_000_000), env, rate=500.0, seconds=0.2)
    # 3 ms of compute in 2 ms periods: every iteration is late, one tick skipped after each
    assert slow["missed"].all() and (slow["compute"] >= 3_000_000).all()
    assert slow["ticks_skipped"] >= len(slow["compute"]) - 1
    assert len(slow["compute"]) <= 0.2 * 500 / 2 + 1


def test_percentiles_are_in_microseconds():
    bench = load_bench()
    ns = np.arange(1, 1001) * 1000  # 1 .. 1000 us
    p50, p90, p99, p999, top = bench.percentiles_us(ns)
    assert (round(p50, 1), round(p90, 1), round(p99, 2), top) == (500.5, 900.1, 990.01, 1000.0)
