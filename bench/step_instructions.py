"""Instructions per act and per learn step of a Shepherd on the numpy reference, counted
by valgrind (callgrind), so two checkouts compare on a machine whose timings drift.

Run: python bench/step_instructions.py [--resolution 7] [--against OLD_CHECKOUT]
(needs `valgrind` on PATH; about 90 s a count, four counts a checkout). Each count runs
a child under callgrind that plays a recorded WaterWorld game (one run, 8 creeps) and
calls only act, or only learn, for S steps; the count at S = 1,200 minus the count at
S = 200, over 1,000, is the instructions a step costs, the start-up cancelling out.
Wall-clock benchmarks (`bench/agent_speed.py`) vary by 30% from day to day on a shared
machine; these counts repeat to within about 2% (a step is some 160,000-190,000).
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SHORT, LONG = 200, 1200

CHILD = """
import sys
import numpy as np
from shepherd.agents.shepherd import Shepherd
from shepherd.env import WaterWorldVectorEnv
resolution, steps, most = (int(a) for a in sys.argv[1:4])
what = sys.argv[4]
env = WaterWorldVectorEnv(1, num_creeps=8, continuous=True)
obs, _ = env.reset(seed=0)
rng = np.random.default_rng(0)
frames = [obs]
for _ in range(100 + most + 1):  # as many frames for every count: the game cancels out
    obs, *_ = env.step(rng.integers(0, 5, size=1))
    frames.append(obs)
agent = Shepherd(resolution, env.rules, 1, rng=0, kernels="numpy")
zeros = np.zeros(1, np.float32)
actions = [np.array([t % 5]) for t in range(len(frames))]
for t in range(100):  # warm: the placement cache and numpy's first calls
    agent.learn(frames[t], agent.act(frames[t]), zeros, frames[t + 1])
for t in range(100, 100 + steps):
    if what == "act":
        agent.act(frames[t])
    else:
        agent.learn(frames[t], actions[t], zeros, frames[t + 1])
"""


def count(checkout: Path, resolution: int, steps: int, what: str) -> int:
    """Instructions callgrind counts for a child that imports shepherd from `checkout`."""
    env = dict(os.environ, PYTHONPATH=str(checkout), PYTHONHASHSEED="0")
    done = subprocess.run(
        ["valgrind", "--tool=callgrind", "--callgrind-out-file=/dev/null"]
        + [sys.executable, "-c", CHILD, str(resolution), str(steps), str(LONG), what],
        env=env,
        capture_output=True,
        text=True,
    )
    found = re.search(r"Collected : (\d+)", done.stderr)
    if done.returncode or not found:
        sys.exit(f"callgrind failed on {checkout}:\n{done.stderr[-2000:]}")
    return int(found.group(1))


def per_step(checkout: Path, resolution: int) -> dict[str, float]:
    """Instructions per act step and per learn step."""
    return {
        what: (count(checkout, resolution, LONG, what) - count(checkout, resolution, SHORT, what))
        / (LONG - SHORT)
        for what in ("act", "learn")
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--resolution", type=int, default=7)
    parser.add_argument("--against", type=Path, help="also count this checkout of shepherd")
    args = parser.parse_args()
    if shutil.which("valgrind") is None:
        sys.exit("step_instructions needs valgrind on PATH (e.g. apt install valgrind)")
    sides = {"this": ROOT}
    if args.against is not None:
        if not (args.against / "shepherd" / "__init__.py").is_file():
            sys.exit(f"--against: {args.against} is not a shepherd checkout")
        sides["against"] = args.against.resolve()
    counts = {name: per_step(path, args.resolution) for name, path in sides.items()}
    print(f"N{args.resolution}, numpy, one run: instructions per step (callgrind)")
    print(f"{'side':8} {'act':>10} {'learn':>10} {'both':>10}  checkout")
    for name, c in counts.items():
        both = c["act"] + c["learn"]
        print(f"{name:8} {c['act']:>10,.0f} {c['learn']:>10,.0f} {both:>10,.0f}  {sides[name]}")
    if "against" in counts:
        new, old = (sum(counts[s].values()) for s in ("this", "against"))
        print(f"this / against: {new / old:.3f}")


if __name__ == "__main__":
    main()
