"""Report speed at scale: a synthetic results folder of 400 runs x 150,000 steps.

Run: python bench/report_speed.py [--runs 400] [--steps 150000]. Writes the folder (10
compositions x 40 seeds, sparse random catches like a learning agent's), then times
`shepherd-report` on it in a subprocess and prints its wall time and peak memory.
"""

from __future__ import annotations

import argparse
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from shepherd.harness.store import steps_table, write_json, write_run


def make_folder(out: Path, runs: int, steps: int) -> None:
    write_json(out / "experiment.json", {"config": {"steps": steps}})
    names = ["N3", "N7", "N23", "multi_3_7_23", "N5", "N10", "N20", "N30", "random", "greedy"]
    kinds = {"N3": [3], "N7": [7], "N23": [23], "N5": [5], "N10": [10], "N20": [20], "N30": [30]}
    rng = np.random.default_rng(0)
    for i in range(runs):
        name, seed = names[i % len(names)], i // len(names)
        kind = (
            "multi"
            if name.startswith("multi")
            else name
            if name in ("random", "greedy")
            else "shepherd"
        )
        config = {
            "agent": {"kind": kind, "resolutions": kinds.get(name, [3, 7, 23])},
            "steps": steps,
        }
        catch = rng.random(steps)
        green, red = catch < 0.03, catch > 0.985
        reset = rng.random(steps) < 0.002
        reward = green.astype(np.float32) - red + 5.0 * reset
        write_run(
            out,
            name,
            seed,
            steps_table(reward, green, red, reset),
            {"config": config, "wall_seconds": 10.0, "hash": "synthetic"},
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--runs", type=int, default=400)
    parser.add_argument("--steps", type=int, default=150_000)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp)
        start = time.perf_counter()
        make_folder(out, args.runs, args.steps)
        print(
            f"wrote {args.runs} runs x {args.steps:,} steps in {time.perf_counter() - start:.1f} s"
        )
        start = time.perf_counter()
        subprocess.run(
            [sys.executable, "-m", "shepherd.cli.report", str(out)], check=True, capture_output=True
        )
        wall = time.perf_counter() - start
        peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 2**20  # KiB -> GiB
        print(
            f"shepherd-report: {wall:.1f} s wall, peak memory {peak:.2f} GiB "
            f"(targets: under 60 s and 4 GiB)"
        )


if __name__ == "__main__":
    main()
