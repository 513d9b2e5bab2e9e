"""Fig. 3's question with intervals: does each resolution still learn late in the run, or
has it saturated? The tables of docs/reproduction.md's Fig. 3 section.

Run: python scripts/fig3_windows.py outputs/paper_fig3 [--window 15000]

Per composition (resolution), over its seeds: the total reward, the reward per 1,000
steps in the last `window` steps and in the `window` before them, and their difference
(last minus previous), each the mean over seeds with a 95% percentile bootstrap interval.
A difference whose interval lies above 0 is a Shepherd still learning at the end; one
whose interval holds 0 has, within what the seeds can tell, saturated.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq

from shepherd.harness.store import scan
from shepherd.report import natural_key
from shepherd.report.stats import bootstrap_mean_ci


def per_seed(folder: Path, window: int) -> dict[str, np.ndarray]:
    """composition -> (S, 3): total, previous window's and last window's reward per 1,000."""
    rows: dict[str, list] = {}
    for run in scan(folder).runs:
        reward = pq.read_table(run.path, columns=["reward"])["reward"].to_numpy()
        reward = reward.astype(np.float64)
        last = reward[-window:].sum() * 1000 / window
        previous = reward[-2 * window : -window].sum() * 1000 / window
        rows.setdefault(run.agent, []).append((reward.sum(), previous, last))
    return {name: np.array(values) for name, values in rows.items()}


def cell(values: np.ndarray, rng) -> str:
    mean, low, high = bootstrap_mean_ci(values, rng)
    return f"{float(mean):,.1f} ({float(low):,.1f} to {float(high):,.1f})"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folder", type=Path)
    parser.add_argument("--window", type=int, default=15000)
    args = parser.parse_args()
    table = per_seed(args.folder, args.window)
    rng = np.random.default_rng(0)
    w = f"{args.window:,}"
    print(
        f"| Shepherd | seeds | total reward | per 1,000 steps, the {w} before the last "
        f"| per 1,000 steps, last {w} | last minus before |"
    )
    print("|---|---|---|---|---|---|")
    for name in sorted(table, key=natural_key):
        values = table[name]
        cells = [cell(values[:, 0], rng), cell(values[:, 1], rng), cell(values[:, 2], rng)]
        cells.append(cell(values[:, 2] - values[:, 1], rng))
        print(f"| {name} | {len(values)} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
