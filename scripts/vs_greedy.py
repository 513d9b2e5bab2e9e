"""How far each composition of a tuning folder is from greedy-velocity: the tables of
docs/tuning.md's issue-19 sections.

Run: python scripts/vs_greedy.py outputs/tuning_tilings [--reference multi_3_7_23]
     [--early 50000]

Per composition, over the seeds every composition has: the total reward and the reward
over the first `early` steps (mean over seeds, 95% percentile bootstrap interval), the
ratio of those means to greedy's on the same seeds (interval: the seeds resampled jointly,
so the ratio's interval is paired), and the per-seed difference from `reference`. The
folder must hold a `greedy` composition.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq

from shepherd.harness.store import scan
from shepherd.report import natural_key
from shepherd.report.stats import DEFAULT_RESAMPLES, bootstrap_mean_ci


def totals(folder: Path, early: int) -> dict[str, dict[int, tuple[float, float]]]:
    """composition -> seed -> (total reward, reward over the first `early` steps)."""
    table: dict[str, dict[int, tuple[float, float]]] = {}
    for run in scan(folder).runs:
        reward = pq.read_table(run.path, columns=["reward"])["reward"].to_numpy()
        reward = reward.astype(np.float64)
        table.setdefault(run.agent, {})[run.seed] = (reward.sum(), reward[:early].sum())
    return table


def interval(values: np.ndarray, rng, signed: bool = False) -> str:
    mean, low, high = (float(v) for v in bootstrap_mean_ci(values, rng))
    form = "{:+,.0f}" if signed else "{:,.0f}"
    return f"{form.format(mean)} ({form.format(low)} to {form.format(high)})"


def ratio(values: np.ndarray, greedy: np.ndarray, rng) -> str:
    """Ratio of means with the seeds resampled jointly: (S,) and (S,) -> 'r (lo to hi)'."""
    picks = rng.integers(0, len(values), size=(DEFAULT_RESAMPLES, len(values)))
    ratios = values[picks].mean(axis=1) / greedy[picks].mean(axis=1)
    low, high = np.percentile(ratios, [2.5, 97.5])
    return f"{values.mean() / greedy.mean():.3f} ({low:.3f} to {high:.3f})"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folder", type=Path)
    parser.add_argument("--reference", default="multi_3_7_23")
    parser.add_argument("--early", type=int, default=50000)
    args = parser.parse_args()
    table = totals(args.folder, args.early)
    if "greedy" not in table or args.reference not in table:
        raise SystemExit(f"{args.folder} needs compositions greedy and {args.reference}")
    seeds = sorted(set.intersection(*(set(runs) for runs in table.values())))
    values = {name: np.array([runs[s] for s in seeds]) for name, runs in table.items()}
    greedy, reference = values["greedy"], values[args.reference]
    rng = np.random.default_rng(0)
    e = f"{args.early:,}"
    print(f"seeds {seeds[0]}-{seeds[-1]} ({len(seeds)})\n")
    print(
        f"| composition | total reward | first {e} steps | total / greedy "
        f"| first {e} / greedy | total minus {args.reference} (paired) |"
    )
    print("|---|---|---|---|---|---|")
    for name in sorted(values, key=natural_key):
        x = values[name]
        cells = [interval(x[:, 0], rng), interval(x[:, 1], rng)]
        cells += [ratio(x[:, 0], greedy[:, 0], rng), ratio(x[:, 1], greedy[:, 1], rng)]
        cells.append(interval(x[:, 0] - reference[:, 0], rng, signed=True))
        print(f"| {name} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
