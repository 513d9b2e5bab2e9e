"""What pruning saves a search: the same Optuna search (search/tune_shepherd, cheap tabular
trials) run twice from empty folders, without and with a MedianPruner, and the run-steps,
wall time, trial states and best value of each.

Run: python bench/pruned_search.py [--trials 12] [--steps 20000] [--every 2000]
(the tune extra; each search in its own temp folder, one worker, seeds one after another,
so a pruned trial's cost is the steps its first seed played).

Both searches use the same sampler seed: they ask the same values until the first pruned
trial, whose reported value TPE then reads, so later trials may differ. The pruner here is
the ego searches' (conf/experiment/search/tune_dqn_ego.yaml), scaled to the trial length:
5 start-up trials would leave little to prune in 12, so 3, and a warm-up of a fifth of the
run instead of a third.

Result on the project's 2-core machine (2026-12-24, beside two niced background runs),
defaults:

    12 trials of 2 seeds x 20,000 steps, tune_shepherd's space
    unpruned:   480,000 run-steps,  193.8 s, 12 complete; best trial 11: 41.2
    pruned  :   340,000 run-steps,  158.8 s, 8 complete, 4 pruned; best trial 11: 41.2
    pruned / unpruned run-steps: 0.71

The same best trial for 71% of the run-steps; 4 of the 9 trials past the start-up were
stopped, on average after 5,000 of its 40,000 steps (the warm-up is 4,000).
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def search(folder: Path, args, pruned: bool) -> dict:
    """One search into `folder`: its wall time and what its study holds."""
    import optuna

    sweep = folder / "sweep"
    command = [
        sys.executable,
        "-m",
        "shepherd.cli.run",
        "-m",
        "experiment=search/tune_shepherd",
        f"steps={args.steps}",
        "seeds=2",
        "workers=1",
        "batch_size=1",
        f"hydra.sweeper.n_trials={args.trials}",
        f"hydra.sweep.dir={sweep}",
    ]
    if pruned:
        warmup = args.steps // 5
        command += [
            f"hydra.sweeper.report_every={args.every}",
            "++hydra.sweeper.pruner={_target_:optuna.pruners.MedianPruner,"
            f"n_startup_trials:3,n_warmup_steps:{warmup}}}",
        ]
    start = time.perf_counter()
    done = subprocess.run(command, cwd=folder, capture_output=True, text=True)
    wall = time.perf_counter() - start
    if done.returncode != 0:
        sys.exit(f"the search failed:\n{done.stderr[-2000:]}")
    study = optuna.load_study(study_name="tune_shepherd", storage=f"sqlite:///{sweep}/study.db")
    trials = study.get_trials()
    states = {}
    steps = 0
    for trial in trials:
        states[trial.state.name] = states.get(trial.state.name, 0) + 1
        if trial.state.name == "PRUNED":
            steps += max(trial.intermediate_values)  # its first seed stopped there
        else:
            steps += 2 * args.steps
    complete = [t for t in trials if t.state.name == "COMPLETE"]
    best = max(complete, key=lambda t: t.value)
    return {"wall": wall, "steps": steps, "states": states, "best": best}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=12)
    parser.add_argument("--steps", type=int, default=20000)
    parser.add_argument("--every", type=int, default=2000)
    args = parser.parse_args()
    results = {}
    for pruned in (False, True):
        with tempfile.TemporaryDirectory(prefix="pruned_search") as folder:
            results[pruned] = search(Path(folder), args, pruned)
    print(f"{args.trials} trials of 2 seeds x {args.steps:,} steps, tune_shepherd's space")
    for pruned, r in results.items():
        states = ", ".join(f"{n} {s.lower()}" for s, n in sorted(r["states"].items()))
        best = r["best"]
        print(
            f"{'pruned  ' if pruned else 'unpruned'}: {r['steps']:>9,} run-steps, "
            f"{r['wall']:6.1f} s, {states}; best trial {best.number}: {best.value:.1f}"
        )
    ratio = results[True]["steps"] / results[False]["steps"]
    print(f"pruned / unpruned run-steps: {ratio:.2f}")


if __name__ == "__main__":
    main()
