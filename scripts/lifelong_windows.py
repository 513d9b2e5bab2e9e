"""Score per 1,000 steps in windows around a life-long folder's first event, per
composition: the tables of docs/lifelong.md.

Run: python scripts/lifelong_windows.py outputs/lifelong_add --windows=-1000:0,0:1000,1000:5000
[--score reward|green]. A window a:b is [s + a, s + b) around the event's step s (the
folder's first event). Prints, per composition, the mean over seeds of the score per
1,000 steps in each window with a 95% percentile bootstrap interval, and the number of
seeds.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from shepherd.harness.events import run_events
from shepherd.harness.store import StoreError, read_results, scan
from shepherd.report.stats import bootstrap_mean_ci


def first_event_step(folder: Path) -> int:
    """The step of the first event of any run in the folder."""
    steps = [e.step for run in scan(folder).runs for e in run_events(run.config)]
    if not steps:
        raise SystemExit(f"{folder}: no run has events")
    return min(steps)


def window_rates(scores: np.ndarray, start: int, stop: int) -> np.ndarray:
    """(seeds, T) scores -> (seeds,) mean score per 1,000 steps over [start, stop)."""
    return scores[:, start:stop].mean(axis=1) * 1000


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folder", type=Path)
    parser.add_argument("--windows", default="-5000:0,0:1000,1000:5000")
    parser.add_argument("--score", choices=("reward", "green"), default="reward")
    args = parser.parse_args()
    try:
        results = read_results(args.folder, ["step", args.score])
        step = first_event_step(args.folder)
    except StoreError as err:
        raise SystemExit(f"error: {err}") from None
    windows = [tuple(int(x) for x in w.split(":")) for w in args.windows.split(",")]
    print(f"event at step {step}; score: {args.score} per 1,000 steps, mean [95% CI]")
    print("composition | seeds | " + " | ".join(f"[s{a:+}, s{b:+})" for a, b in windows))
    for agent, runs in results.groupby("agent", observed=True):
        table = runs.pivot(index="seed", columns="step", values=args.score).to_numpy(np.float64)
        cells = []
        rng = np.random.default_rng(0)  # per composition: its CIs whatever else is in the folder
        for a, b in windows:
            mean, low, high = bootstrap_mean_ci(
                window_rates(table, step + a, step + b)[:, None], rng
            )
            cells.append(f"{mean[0]:.1f} [{low[0]:.1f}, {high[0]:.1f}]")
        print(f"{agent} | {len(table)} | " + " | ".join(cells))


if __name__ == "__main__":
    main()
