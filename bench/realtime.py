"""Real-time control: the agent in a fixed-rate loop against the game, deadlines and latency.

Run: python bench/realtime.py [--seconds 3] [--rates 1000 10000] [--agents "Multi tiled"].
For Multi-Shepherd(3, 7, 23), the tuned and the tiled presets (conf/agent/multi_3_7_23.yaml,
multi_tiled.yaml) and N90 (8,100 Ids, Q 1.3 GB) at each rate, every period of a fixed
schedule reads the observation, acts, steps the game (the single `WaterWorld`, 8 creeps,
continuous) and learns, then waits for the next tick. Prints per agent and rate: the
achieved loop rate, missed deadlines (an iteration that finished after the end of its
period, for whatever reason: compute, the game, a late wake-up), the share whose act +
learn alone exceeded the period ("over"), ticks skipped after misses, the compute latency
of act + learn (p50, p90, p99, p99.9, max), the game step's, and how late the loop woke
for its tick.

Timing: `time.perf_counter_ns` throughout. Waiting sleeps (`time.sleep`, which overshoots
by ~50-100 us on Linux: the kernel's timer slack plus the wake-up) until ~100 us before the
tick, then busy-waits the rest, so ticks start within a few us while the loop does not
spin the core for a whole period at 1 kHz; at 10 kHz (100 us periods) it only busy-waits.
After a miss the schedule is not caught up in a burst: the next iteration starts at the
next tick still ahead (the ticks skipped are counted), as a controller drops late samples.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from shepherd.conf import multi_args

from shepherd.agents.multi import MultiShepherd
from shepherd.agents.shepherd import Shepherd
from shepherd.env import Rules, WaterWorld

AGENTS = {
    "Multi(3,7,23)": [3, 7, 23],
    "Multi tuned": [3, 7, 23],
    "Multi tiled": [3, 7, 23],
    "N90": [90],
}
#: the agents built from a preset of conf/agent/
PRESETS = {"Multi tuned": "multi_3_7_23", "Multi tiled": "multi_tiled"}
SPIN_NS = 100_000  # busy-wait the last 100 us: sleep's overshoot is about that
WARMUP_STEPS = 200  # untimed steps first: caches, allocator, the draws' first block


def make(name: str, resolutions, rules: Rules):
    if len(resolutions) == 1:
        return Shepherd(resolutions[0], rules, 1, rng=0)
    settings = multi_args(PRESETS[name]) if name in PRESETS else {}
    return MultiShepherd.of(resolutions, rules, 1, rng=0, **settings)


def wait_until(deadline_ns: int) -> None:
    """Sleep until SPIN_NS before `deadline_ns` (perf_counter_ns), then busy-wait to it."""
    remaining = deadline_ns - time.perf_counter_ns()
    if remaining > SPIN_NS:
        time.sleep((remaining - SPIN_NS) / 1e9)
    while time.perf_counter_ns() < deadline_ns:
        pass


def control_loop(agent, env, rate: float, seconds: float) -> dict[str, np.ndarray | int]:
    """Run the fixed-rate loop for `seconds`; returns per-iteration (T,) ns arrays
    `compute` (act + learn), `game` (env.step), `wake` (lateness of the start past its
    tick), bool `missed`, and `ticks_skipped` and `elapsed_ns`."""
    period = int(round(1e9 / rate))
    obs = env.reset(seed=0)[0][None]  # (1, obs); one array object per step, as the runner
    for _ in range(WARMUP_STEPS):
        obs = _step(agent, env, obs)[0]
    capacity = int(rate * seconds) + 1
    compute, game, wake = (np.zeros(capacity, np.int64) for _ in range(3))
    missed = np.zeros(capacity, bool)
    skipped = 0
    start = time.perf_counter_ns()
    tick, end = start, start + int(seconds * 1e9)
    n = 0
    while tick < end and n < capacity:
        wait_until(tick)
        t0 = time.perf_counter_ns()
        obs, t1, t2, t3 = _step(agent, env, obs, t0)
        compute[n], game[n], wake[n] = (t1 - t0) + (t3 - t2), t2 - t1, t0 - tick
        missed[n] = t3 > tick + period
        n += 1
        tick += period
        if t3 > tick:  # late: skip to the next tick still ahead
            behind = (t3 - tick) // period + 1
            skipped += int(behind)
            tick += int(behind) * period
    elapsed = time.perf_counter_ns() - start
    return {
        "compute": compute[:n],
        "game": game[:n],
        "wake": wake[:n],
        "missed": missed[:n],
        "ticks_skipped": skipped,
        "elapsed_ns": elapsed,
    }


def _step(agent, env, obs, t0=None):
    """act, step the game, learn; returns (next obs, t_after_act, t_after_step, t_end)."""
    actions = agent.act(obs)
    t1 = time.perf_counter_ns()
    row, reward, _, _, info = env.step(int(actions[0]))
    t2 = time.perf_counter_ns()
    next_obs = row[None]
    agent.learn(obs, actions, np.array([reward]), next_obs, np.array([not info["redealt"]]))
    return next_obs, t1, t2, time.perf_counter_ns()


def percentiles_us(ns: np.ndarray) -> list[float]:
    """p50, p90, p99, p99.9 and max of (T,) ns, in us."""
    return list(np.percentile(ns, [50, 90, 99, 99.9]) / 1e3) + [ns.max() / 1e3]


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--seconds", type=float, default=3.0, help="timed seconds per run")
    parser.add_argument(
        "--rates", type=float, nargs="+", default=[1000.0, 10000.0], help="loop rates in Hz"
    )
    parser.add_argument("--agents", nargs="+", default=list(AGENTS), choices=list(AGENTS))
    args = parser.parse_args()
    rules = Rules(num_creeps=8)
    print(
        f"{'agent':14s} {'rate Hz':>8s} {'got Hz':>8s} {'iters':>7s} {'missed %':>9s} "
        f"{'over %':>7s} {'skipped':>8s} | act+learn us: {'p50':>6s} {'p90':>6s} {'p99':>6s} "
        f"{'p99.9':>7s} {'max':>7s} | game us: {'p50':>5s} {'p99':>6s} | wake p99 us"
    )
    for name, resolutions in AGENTS.items():
        if name not in args.agents:
            continue
        agent = make(name, resolutions, rules)  # one agent learns on across the rates
        for rate in args.rates:
            env = WaterWorld(num_creeps=8, continuous=True)
            out = control_loop(agent, env, rate, args.seconds)
            iters = len(out["compute"])
            got = iters / (out["elapsed_ns"] / 1e9)
            c = percentiles_us(out["compute"])
            g = percentiles_us(out["game"])
            over = (out["compute"] > 1e9 / rate).mean()  # act + learn alone overran
            print(
                f"{name:14s} {rate:8,.0f} {got:8,.0f} {iters:7,d} "
                f"{100 * out['missed'].mean():9.2f} {100 * over:7.2f} "
                f"{out['ticks_skipped']:8,d} | "
                f"{'':13s} {c[0]:6.1f} {c[1]:6.1f} {c[2]:6.1f} {c[3]:7.1f} {c[4]:7.0f} | "
                f"{'':8s} {g[0]:5.1f} {g[2]:6.1f} | {np.percentile(out['wake'], 99) / 1e3:7.1f}"
            )
        del agent


if __name__ == "__main__":
    main()
