"""Reward per window of a Multi-Shepherd against the sum of its components, per seed.

Run: python scripts/windows.py outputs/paper_fig4 [--window 5000] [--multi multi_3_7_23]
[--parts N3 N7 N23]. Prints, per window of steps, the mean over seeds of the Multi-
Shepherd's reward and of its parts' summed reward on the same seed, and the difference
with a 95% percentile bootstrap interval over seeds (docs/reproduction.md, Fig. 4).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from shepherd.harness.store import StoreError, read_results
from shepherd.report.stats import bootstrap_mean_ci


def window_rewards(results, agent: str, window: int) -> dict[int, np.ndarray]:
    """seed -> (W,) reward summed per full window, for every finished run of `agent`."""
    runs = results[results["agent"] == agent]
    if runs.empty:
        raise SystemExit(
            f"no finished runs of agent={agent}; the folder has {sorted(results['agent'].unique())}"
        )
    out = {}
    for seed, run in runs.groupby("seed"):
        reward = run.sort_values("step")["reward"].to_numpy(np.float64)
        usable = len(reward) // window * window
        out[int(seed)] = reward[:usable].reshape(-1, window).sum(axis=1)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folder", type=Path)
    parser.add_argument("--window", type=int, default=5000)
    parser.add_argument("--multi", default="multi_3_7_23")
    parser.add_argument("--parts", nargs="+", default=["N3", "N7", "N23"])
    parser.add_argument("--resamples", type=int, default=2000)
    args = parser.parse_args()
    try:
        results = read_results(args.folder, ["step", "reward"])
    except StoreError as err:
        raise SystemExit(f"windows.py: error: {err}") from None
    results["agent"] = results["agent"].astype(str)
    multi = window_rewards(results, args.multi, args.window)
    parts = [window_rewards(results, p, args.window) for p in args.parts]
    seeds = sorted(set(multi).intersection(*parts))
    m = np.array([multi[s] for s in seeds])  # (S, W)
    summed = np.array([sum(p[s] for p in parts) for s in seeds])
    diff, low, high = bootstrap_mean_ci(m - summed, np.random.default_rng(0), args.resamples)
    print(f"{len(seeds)} seeds; {args.multi} against {' + '.join(args.parts)}")
    print(f"{'steps':>15} {args.multi:>14} {'sum':>9} {'difference (95% CI)':>28}")
    for k in range(m.shape[1]):
        steps = f"{k * args.window}-{(k + 1) * args.window}"
        print(
            f"{steps:>15} {m[:, k].mean():14.1f} {summed[:, k].mean():9.1f} "
            f"{diff[k]:+9.1f} ({low[k]:+.1f} to {high[k]:+.1f})"
        )


if __name__ == "__main__":
    main()
