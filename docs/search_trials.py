"""The trials of a `shepherd-run -m` search as a table: each job's swept values and its
objective, best first, with the budget spent (runs, run-steps, wall time).

    python docs/search_trials.py outputs/tune_dqn/<date>

Reads only the job folders (their .hydra/overrides.yaml and results), so it also tables a
search that was stopped before its sweeper wrote optimization_results.yaml.
"""

from __future__ import annotations

import sys
from pathlib import Path

import yaml

from shepherd.harness.compose import compositions
from shepherd.harness.store import read_experiment, scan
from shepherd.report.objective import ObjectiveError, objective_value


def trials(sweep: Path) -> list[dict]:
    """One row per job folder: its number, swept values, objective, runs and wall time."""
    rows = []
    jobs = sorted((p for p in sweep.iterdir() if p.name.isdigit()), key=lambda p: int(p.name))
    for job in jobs:
        overrides = yaml.safe_load((job / ".hydra" / "overrides.yaml").read_text()) or []
        swept = dict(o.split("=", 1) for o in overrides if o.startswith("agent."))
        row = {"trial": int(job.name), **swept, "objective": None, "runs": 0, "wall_s": 0.0}
        row["failed"] = (job / "error.log").exists()
        experiment = read_experiment(job)
        if experiment is not None:
            cfg = experiment["config"]
            names = [spec["name"] for spec in compositions(cfg)]
            seeds = list(range(cfg["first_seed"], cfg["first_seed"] + cfg["seeds"]))
            try:
                row["objective"], row["runs"] = objective_value(job, cfg["objective"], names, seeds)
            except ObjectiveError:
                pass
            batches = {}
            for run in scan(job).runs:  # a run records its batch's wall time
                batches[tuple(run.meta.get("batch_seeds") or [run.seed])] = run.meta.get(
                    "wall_seconds", 0.0
                )
            row["wall_s"] = round(sum(batches.values()), 1)
            row["steps"] = cfg["steps"]
        rows.append(row)
    return rows


def table(rows: list[dict]) -> str:
    """Markdown, best objective first; failed and unfinished trials last."""
    keys = [k for k in rows[0] if k not in ("objective", "runs", "wall_s", "steps", "failed")]
    keys += ["objective", "runs", "wall_s"]
    ordered = sorted(
        rows, key=lambda r: -r["objective"] if r["objective"] is not None else float("inf")
    )
    short = [k.removeprefix("agent.").removeprefix("sb3_kwargs.") for k in keys]
    lines = ["| " + " | ".join(short) + " |", "|" + "---|" * len(keys)]
    for row in ordered:
        cells = []
        for key in keys:
            value = row.get(key)
            if key == "objective":
                if value is None:
                    value = "failed" if row["failed"] else "unfinished"
                else:
                    value = f"{value:.1f}"
            elif isinstance(value, str):
                try:
                    value = f"{float(value):.3g}"
                except ValueError:
                    pass
            cells.append(str(value))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main(sweep: str) -> None:
    rows = trials(Path(sweep))
    print(table(rows))
    runs = sum(r["runs"] for r in rows)
    steps = sum(r["runs"] * r.get("steps", 0) for r in rows)
    wall = sum(r["wall_s"] for r in rows)
    print(
        f"\n{len(rows)} trials, {runs} runs, {steps:,} run-steps, "
        f"{wall / 3600:.2f} h of batch wall time"
    )


if __name__ == "__main__":
    main(sys.argv[1])
