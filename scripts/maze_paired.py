"""Last-step success of a goal task's compositions in windows of steps, each paired with a
reference composition on the same seeds: the tuning tables of docs/maze.md.

Run: python scripts/maze_paired.py outputs/maze_tuning_stop [--reference multi_5_10]
     [--reference-folder outputs/other] [--windows 0 10000 20000 30000] [--lifelong]

Per composition and window [a, b): the mean over seeds of the share of episodes ending in
the window that end on the goal (success at their last step; lifelong: goals per 1,000
steps), with a 95% percentile bootstrap interval over seeds, and the per-seed difference
from the reference (paired: the seeds resampled together). Also the touched rate over the
whole run (the goal reached at any step of an episode).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from shepherd.harness.store import read_results
from shepherd.report import natural_key
from shepherd.report.stats import bootstrap_mean_ci


def per_seed(frame, windows: list[int], lifelong: bool) -> dict[str, dict[int, np.ndarray]]:
    """composition -> seed -> (W,) score per window (NaN where no episode ends there)."""
    out: dict[str, dict[int, np.ndarray]] = {}
    for (agent, seed), run in frame.groupby(["agent", "seed"], observed=True):
        run = run.sort_values("step")
        step = run["step"].to_numpy()
        scores = []
        for a, b in zip(windows[:-1], windows[1:]):
            inside = (step >= a) & (step < b)
            if lifelong:
                scores.append(1000.0 * run["green"].to_numpy()[inside].sum() / max(1, inside.sum()))
                continue
            ends = inside & run["reset"].to_numpy()
            success = run["success"].to_numpy()[ends]
            scores.append(success.mean() if len(success) else np.nan)
        out.setdefault(str(agent), {})[int(seed)] = np.array(scores)
    return out


def touched(frame) -> dict[str, float]:
    """composition -> share of episodes in which the goal was reached at any step."""
    out = {}
    for agent, runs in frame.groupby("agent", observed=True):
        shares = []
        for _, run in runs.groupby("seed"):
            run = run.sort_values("step")
            episode = np.concatenate([[0], np.cumsum(run["reset"].to_numpy())[:-1]])
            ended = episode < episode.max() if run["reset"].any() else episode < 0
            hit = np.bincount(episode[ended], run["green"].to_numpy()[ended] > 0)
            count = np.bincount(episode[ended])
            shares.append(np.mean(hit[count > 0] > 0) if count.any() else np.nan)
        out[str(agent)] = float(np.nanmean(shares))
    return out


def cell(values: np.ndarray, rng, signed: bool = False) -> str:
    values = values[~np.isnan(values)]
    if len(values) == 0:
        return "-"
    mean, low, high = (float(v) for v in bootstrap_mean_ci(values, rng))
    form = "{:+.3f}" if signed else "{:.3f}"
    return f"{form.format(mean)} ({form.format(low)} to {form.format(high)})"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folder", type=Path)
    parser.add_argument("--reference", default="multi_5_10")
    parser.add_argument(
        "--reference-folder",
        type=Path,
        help="the folder the reference's runs are in (default: the folder itself), for a "
        "reference of another experiment on the same seeds",
    )
    parser.add_argument("--windows", type=int, nargs="+", default=[0, 10000, 20000, 30000])
    parser.add_argument("--lifelong", action="store_true", help="goals per 1,000 steps")
    args = parser.parse_args()
    frame = read_results(args.folder, columns=["step", "green", "reset", "success"])
    scores = per_seed(frame, args.windows, args.lifelong)
    if args.reference_folder is not None:
        theirs = read_results(args.reference_folder, columns=["step", "green", "reset", "success"])
        theirs = per_seed(theirs[theirs["agent"] == args.reference], args.windows, args.lifelong)
        scores.setdefault(args.reference, theirs.get(args.reference, {}))
    if not scores.get(args.reference):
        raise SystemExit(f"no composition {args.reference} in {args.folder}: {sorted(scores)}")
    hits = {} if args.lifelong else touched(frame)
    rng = np.random.default_rng(0)
    reference = scores[args.reference]
    spans = [f"{a // 1000}-{b // 1000}k" for a, b in zip(args.windows[:-1], args.windows[1:])]
    print(
        "| composition | seeds | "
        + " | ".join(spans)
        + f" | last window - {args.reference} |"
        + (" touched |" if hits else "")
    )
    print("|---" * (len(spans) + 3 + bool(hits)) + "|")
    for agent in sorted(scores, key=natural_key):
        seeds = sorted(set(scores[agent]) & set(reference))
        mine = np.stack([scores[agent][s] for s in seeds])
        theirs = np.stack([reference[s] for s in seeds])
        cols = [cell(mine[:, w], rng) for w in range(len(spans))]
        diff = cell(mine[:, -1] - theirs[:, -1], rng, signed=True)
        tail = f" {hits[agent]:.2f} |" if agent in hits else (" - |" if hits else "")
        print(f"| {agent} | {len(seeds)} | " + " | ".join(cols) + f" | {diff} |" + tail)


if __name__ == "__main__":
    main()
