"""The learned weights of a life-long folder's `weights: learned` runs, replayed from
their step logs: when each run noticed the swap, and the weights before and after.

Run: python scripts/learned_weights.py outputs/lifelong_flip [--agent multi_learned].
The estimator (shepherd/lifelong/weights.py) reads only a step's reward, catches and
re-deal, which steps.parquet records, so replaying it on the log gives the run's own
estimates to the bit. Prints, per run, the first step at or after the folder's first
event at which the run read green as bad, and red as good, and its weights then and at
the end; then the mean and median over the runs.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from shepherd.harness.store import StoreError, read_results
from shepherd.lifelong.weights import GIVEN, GoalKindWeights


class _Nobody:
    """The inner agent of a replayed GoalKindWeights: nothing acts or learns."""

    def __init__(self, runs: int):
        self.num_runs = runs

    def observe(self, *args) -> None:
        pass


def replay(steps, rate: float) -> tuple[np.ndarray, np.ndarray]:
    """A run's steps (reward, green, red, reset columns) -> (T, 2) weights after each step
    and (T, 2) whether green, red was read good."""
    weights = GoalKindWeights(_Nobody(1), 2, learned=True, rate=rate)
    columns = [steps[c].to_numpy() for c in ("reward", "green", "red", "reset")]
    estimates, reads = np.empty((len(steps), 2)), np.empty((len(steps), 2), bool)
    for t, (r, g, b, reset) in enumerate(zip(*columns)):
        weights.observe(np.array([r]), np.array([g]), np.array([b]), np.array([reset]))
        estimates[t], reads[t] = weights.estimates[0], weights.reads_good()[0]
    return estimates, reads


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folder", type=Path)
    parser.add_argument("--agent", default="multi_learned")
    parser.add_argument("--step", type=int, default=75000, help="the swap's step")
    parser.add_argument("--rate", type=float, default=0.5, help="the runs' weight_rate")
    args = parser.parse_args()
    try:
        results = read_results(args.folder, ["step", "reward", "green", "red", "reset"])
    except StoreError as err:
        raise SystemExit(f"error: {err}") from None
    runs = results[results.agent == args.agent]
    if runs.empty:
        raise SystemExit(f"no runs of agent={args.agent}")
    noticed = {"green bad": [], "red good": []}
    print(f"given weights [green, red] = {list(GIVEN)}; swap at step {args.step}")
    print("seed | green bad after | red good after | weights just before | at the end")
    for seed, run in runs.groupby("seed"):
        estimates, reads = replay(run.sort_values("step"), args.rate)
        s = args.step
        green_bad = int(np.argmax(~reads[s:, 0])) if (~reads[s:, 0]).any() else None
        red_good = int(np.argmax(reads[s:, 1])) if reads[s:, 1].any() else None
        noticed["green bad"].append(green_bad)
        noticed["red good"].append(red_good)
        print(
            f"{seed} | {green_bad} | {red_good} | {estimates[s - 1].round(3).tolist()} | "
            f"{estimates[-1].round(3).tolist()}"
        )
    for what, steps in noticed.items():
        known = [x for x in steps if x is not None]
        print(
            f"{what}: {len(known)} of {len(steps)} runs, mean {np.mean(known):.0f} steps, "
            f"median {np.median(known):.0f}, max {max(known)}"
        )


if __name__ == "__main__":
    main()
