"""Agent act+learn speed: Shepherds N3, N7, N23, N90 and MultiShepherd(3, 7, 23).

Run: python bench/agent_speed.py [--steps 2000] [--agents N7 "Multi tiled"]
[--against OLD_CHECKOUT [--repeats 3]]. Observations
are recorded first from the batched game (8 creeps, random actions), so only the agent is
timed. Prints run-steps/s at E = 1 and E = 100, single-stream latency percentiles, Q
memory, and the ratio to a naive reference measured here: one Python object and table per
Id, as HRA's tabular code has it. Each agent runs on both kernels
(`shepherd.agents.fast.kernels`: numpy, and numba when installed);
"Multi tuned" is conf/agent/multi_3_7_23.yaml (shared Ids, five velocity bins, per-Shepherd
red weights, lexicographic); "Multi tiled" is conf/agent/multi_tiled.yaml (the same on four
offset tilings per resolution, learning from the max over 1- to 5-step targets).

`--against` compares with another checkout of shepherd (one with the shepherd/conf link)
in the same run: this script times each side in a subprocess whose PYTHONPATH is that
side's root, the sides in turn `--repeats` times (new, old, then old, new, ...: a loaded
machine's drift falls on both), and prints each side's median run-steps/s and the ratio.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from shepherd.conf import multi_args

from shepherd.agents.fast import kernels
from shepherd.agents.grid import Grid
from shepherd.agents.multi import MultiShepherd
from shepherd.agents.shepherd import Shepherd
from shepherd.env import Rules, WaterWorldVectorEnv

try:
    from shepherd.env.waterworld.spaces import split_observation
except ImportError:  # a checkout from before env/ was split by family (--against)
    from shepherd.env.spaces import split_observation

AGENTS = {
    "N3": [3],
    "N7": [7],
    "N23": [23],
    "N90": [90],
    "Multi(3,7,23)": [3, 7, 23],
    "Multi tuned": [3, 7, 23],
    "Multi tiled": [3, 7, 23],
}
#: the agents built from a preset of conf/agent/
PRESETS = {"Multi tuned": "multi_3_7_23", "Multi tiled": "multi_tiled"}
KERNELS = ["numpy"] + (["numba"] if kernels.numba is not None else [])
MEMORY_LIMIT = 8 * 2**30  # skip configurations whose Q alone would exceed this


def record(num_runs: int, steps: int, rules: Rules) -> np.ndarray:
    """(T + 1, E, obs) observations of E boards under random actions."""
    env = WaterWorldVectorEnv(num_runs, num_creeps=rules.num_creeps, continuous=True)
    obs, _ = env.reset(seed=0)
    rng = np.random.default_rng(0)
    out = [obs]
    for _ in range(steps):
        obs, *_ = env.step(rng.integers(0, 5, size=num_runs))
        out.append(obs)
    return np.stack(out)


def tuned_settings(name: str = "Multi tuned") -> dict:
    """MultiShepherd.of's arguments from the agent's preset in conf/agent/ (the resolutions
    are AGENTS')."""
    return multi_args(PRESETS[name])


def make(name, resolutions, rules, num_runs, kernel):
    if len(resolutions) == 1:
        return Shepherd(resolutions[0], rules, num_runs, rng=0, kernels=kernel)
    extra = tuned_settings(name) if name in PRESETS else {}
    return MultiShepherd.of(resolutions, rules, num_runs, rng=0, kernels=kernel, **extra)


def grid_sides(name, resolutions) -> list[int]:
    """Every grid's bins per axis: one per resolution, or per tiling of the preset's (a
    tiling t > 0 has N + 1, `shepherd.agents.grid.tiling_grid`)."""
    tilings = tuned_settings(name).get("tilings", 1) if name in PRESETS else 1
    return [n + (t > 0) for n in resolutions for t in range(tilings)]


def q_bytes(name, resolutions, num_runs) -> int:
    """The Q tables' bytes, from their shapes (without allocating them)."""
    sides = grid_sides(name, resolutions)
    if name in PRESETS:  # shared: (E, 9 V^2 velocity contexts, A, (2N - 1)^2 offsets)
        v = tuned_settings(name)["velocity_bins"]
        return sum(num_runs * 9 * v * v * 5 * (2 * n - 1) ** 2 * 4 for n in sides)
    return sum(num_runs * (n * n) ** 2 * 5 * 4 for n in sides)


def time_agent(agent, trajectory: np.ndarray) -> np.ndarray:
    """Seconds per act+learn step over the trajectory, fed as a runner feeds it (each
    observation one array object, used for acting, then as s' and then as s)."""
    seconds = np.empty(len(trajectory) - 1)
    zeros = np.zeros(trajectory.shape[1], np.float32)
    frames = [frame.copy() for frame in trajectory]
    for t in range(len(trajectory) - 1):
        obs, next_obs = frames[t], frames[t + 1]
        start = time.perf_counter()
        actions = agent.act(obs)
        agent.learn(obs, actions, zeros, next_obs)
        seconds[t] = time.perf_counter() - start
    return seconds


class NaiveId:
    """One Id as a stand-alone tabular learner: its own (S, A) table, its own update."""

    def __init__(self, goal: int, num_states: int, alpha: float, gamma: float):
        self.goal, self.alpha, self.gamma = goal, alpha, gamma
        self.q = np.zeros((num_states, 5), np.float32)

    def update(self, s: int, a: int, s_next: int) -> None:
        y = 1.0 if s_next == self.goal else self.gamma * float(self.q[s_next].max())
        self.q[s, a] += self.alpha * (y - self.q[s, a])


class NaiveShepherds:
    """The naive reference for one run: a list of NaiveIds per grid, looped in Python."""

    def __init__(self, resolutions, rules: Rules, seed: int = 0):
        self.grids = [Grid(n, [0, 0], rules.player_max) for n in resolutions]
        self.ids = [
            [NaiveId(k, g.num_cells, 0.2, 0.9) for k in range(g.num_cells)] for g in self.grids
        ]
        self.rng = np.random.default_rng(seed)

    def act(self, obs: np.ndarray) -> int:
        player, creeps = split_observation(obs[None])
        field = np.zeros(5)
        for grid, ids in zip(self.grids, self.ids):
            s = int(grid.cells(player[0, :2]))
            for is_good, x, y in creeps[0]:
                field += (1.0 if is_good else -1.0) * ids[int(grid.cells(np.array([x, y])))].q[s]
        best = np.flatnonzero(field == field.max())
        return int(self.rng.choice(best))

    def learn(self, obs, action, next_obs) -> None:
        for grid, ids in zip(self.grids, self.ids):
            s, s_next = int(grid.cells(obs[:2])), int(grid.cells(next_obs[:2]))
            for learner in ids:
                learner.update(s, action, s_next)


def time_naive(resolutions, rules, trajectory, steps: int) -> float:
    naive = NaiveShepherds(resolutions, rules)
    start = time.perf_counter()
    for t in range(steps):
        a = naive.act(trajectory[t, 0])
        naive.learn(trajectory[t, 0], a, trajectory[t + 1, 0])
    return steps / (time.perf_counter() - start)


def measure(args, rules: Rules, out) -> None:
    """Time every configuration asked for; out(name, kernel, ids, e, seconds, memory,
    naive_rate) gets each one (seconds None: skipped for memory)."""
    single = record(1, args.steps, rules)
    batch = record(100, max(200, args.steps // 10), rules)
    for name, resolutions in AGENTS.items():
        if name not in args.agents:
            continue
        ids = sum(n * n for n in grid_sides(name, resolutions))
        naive_rate = None
        if name in ("N7", "Multi(3,7,23)") and args.naive_steps > 0:
            naive_rate = time_naive(resolutions, rules, single, args.naive_steps)
        for e, trajectory in ((1, single), (100, batch)):
            memory = q_bytes(name, resolutions, e)
            if memory > MEMORY_LIMIT:
                out(name, "", ids, e, None, memory, None)
                continue
            steps = trajectory if e == 1 or name != "N90" else trajectory[:50]
            for kernel in KERNELS:
                agent = make(name, resolutions, rules, e, kernel)
                time_agent(agent, steps[:3])  # compile (or load) the kernels first
                out(name, kernel, ids, e, time_agent(agent, steps), memory, naive_rate)
                del agent
        if naive_rate:
            print(
                f"{'':14s} naive reference (one object per Id, one run): {naive_rate:,.1f} "
                f"steps/s; x naive compares run-steps/s"
            )


def print_row(name, kernel, ids, e, seconds, memory, naive_rate) -> None:
    if seconds is None:
        skipped = f"skipped: Q needs {memory / 2**30:.0f} GiB"
        print(f"{name:14s} {'':7s} {ids:6d} {e:4d} {skipped:>40s}")
        return
    rate = e / seconds.mean()
    p50, p99 = np.percentile(seconds, [50, 99]) * 1e6
    ratio = f"{rate / naive_rate:8.0f}" if naive_rate else f"{'':8s}"
    print(
        f"{name:14s} {kernel:7s} {ids:6d} {e:4d} {rate:12,.0f} {p50:8.1f} "
        f"{p99:8.1f} {seconds.max() * 1e6:8.1f} {memory:14,d} {ratio}"
    )


def print_json(name, kernel, ids, e, seconds, memory, naive_rate) -> None:
    """One configuration as a JSON line, for `--against`'s parent."""
    if seconds is not None:
        rate, p50 = e / seconds.mean(), float(np.percentile(seconds, 50)) * 1e6
        print(json.dumps({"key": [name, kernel, e], "rate": rate, "p50": p50}), flush=True)


def side(root: Path, args) -> dict:
    """{(agent, kernels, E): (run-steps/s, p50 us)} of one timing of the checkout at root,
    in a subprocess that imports shepherd from it (and writes no bytecode or numba cache
    into it: those go to a temporary folder per checkout)."""
    digest = hashlib.sha256(str(root).encode()).hexdigest()[:12]
    cache = Path(tempfile.gettempdir()) / "shepherd-bench-cache" / digest
    env = dict(os.environ, PYTHONPATH=str(root), PYTHONDONTWRITEBYTECODE="1")
    env["NUMBA_CACHE_DIR"] = str(cache)
    command = [sys.executable, __file__, "--json", "--steps", str(args.steps), "--agents"]
    done = subprocess.run(
        command + args.agents, env=env, capture_output=True, text=True, check=False
    )
    if done.returncode != 0:
        sys.exit(f"timing {root} failed:\n{done.stderr.strip()}")
    rows = [json.loads(line) for line in done.stdout.splitlines() if line.startswith("{")]
    return {tuple(r["key"]): (r["rate"], r["p50"]) for r in rows}


def compare(args) -> None:
    """`--against`: this checkout and the old one timed in turn, medians and the ratio."""
    new, old = Path(__file__).resolve().parents[1], Path(args.against).resolve()
    if not (old / "shepherd" / "__init__.py").is_file():
        sys.exit(f"--against: {old} is not a shepherd checkout (no shepherd/__init__.py)")
    times: dict[str, list[dict]] = {"new": [], "old": []}
    for i in range(args.repeats):
        for label in ("new", "old") if i % 2 == 0 else ("old", "new"):
            times[label].append(side(new if label == "new" else old, args))
            print(f"run {i + 1}/{args.repeats}: {label} timed", file=sys.stderr, flush=True)
    print(f"new: {new}\nold: {old}\nmedians of {args.repeats} runs each, interleaved")
    print(
        f"{'agent':14s} {'kernels':7s} {'E':>4s} {'new steps/s':>12s} {'old steps/s':>12s} "
        f"{'new/old':>8s} {'new p50':>8s} {'old p50':>8s}"
    )
    for key in times["new"][0]:
        rate = {k: statistics.median(t[key][0] for t in times[k]) for k in times}
        p50 = {k: statistics.median(t[key][1] for t in times[k]) for k in times}
        name, kernel, e = key
        print(
            f"{name:14s} {kernel:7s} {e:4d} {rate['new']:12,.0f} {rate['old']:12,.0f} "
            f"{rate['new'] / rate['old']:8.3f} {p50['new']:8.1f} {p50['old']:8.1f}"
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--steps", type=int, default=2000, help="steps timed per configuration")
    parser.add_argument(
        "--naive-steps", type=int, default=200, help="steps for the naive reference"
    )
    parser.add_argument("--agents", nargs="+", default=list(AGENTS), choices=list(AGENTS))
    parser.add_argument(
        "--against", metavar="CHECKOUT", help="also time this checkout of shepherd, in turn"
    )
    parser.add_argument("--repeats", type=int, default=3, help="timings per side (--against)")
    parser.add_argument("--json", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.against:
        compare(args)
        return
    rules = Rules(num_creeps=8)
    if args.json:
        args.naive_steps = 0
        measure(args, rules, print_json)
        return
    print(
        f"{'agent':14s} {'kernels':7s} {'Ids':>6s} {'E':>4s} {'run-steps/s':>12s} "
        f"{'p50 us':>8s} {'p99 us':>8s} {'max us':>8s} {'Q bytes':>14s} {'x naive':>8s}"
    )
    measure(args, rules, print_row)


if __name__ == "__main__":
    main()
