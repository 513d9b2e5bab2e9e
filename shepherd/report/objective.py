"""One number per sweep for a hyperparameter search: what `shepherd-run` returns to Hydra's
sweepers (Optuna, Nevergrad, Ax) as the trial's value.

The objective reads the finished runs of one composition in a results folder and averages
over their seeds one of:

- `reward`: the run's total reward;
- `final_rate`: reward per 1,000 steps over the last `window` share of the run (0.1: the
  last 10%), what a run plays like once it has learned;
- `steps_to`: steps until the trailing `reach_window`-step reward rate first reaches
  `target` points per 1,000 steps (shepherd/report/reach.py's rule); a run that never
  does counts as its length, so a search minimising it prefers the ones that get there.

A search maximises `reward` and `final_rate` and minimises `steps_to` (set
`hydra.sweeper.direction` to match; conf/experiment/search/tune_*.yaml do).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pyarrow.parquet as pq

from shepherd.harness.store import scan_folder
from shepherd.report.reach import first_reach

METRICS = ("reward", "final_rate", "steps_to")


class ObjectiveError(ValueError):
    """An objective that cannot be computed from the folder; the message says why."""


def objective_composition(objective: dict, compositions: list[str]) -> str | None:
    """The composition the objective reads: the one named, else the experiment's only one;
    None if it has several and names none (then there is no objective)."""
    if objective["composition"] is not None:
        return objective["composition"]
    return compositions[0] if len(compositions) == 1 else None


def check_objective(
    objective: dict, compositions: list[str] | None, required: bool = False
) -> None:
    """Refuse a bad objective config before any run: the metric, the composition it
    reads (`required`: a sweeper needs a value, so an experiment of several compositions
    must name one; None: the names are not known yet, not checked), its window and
    target."""
    metric = objective["metric"]
    if metric not in METRICS:
        raise ObjectiveError(f"objective.metric={metric!r} is not one of {list(METRICS)}")
    name = objective["composition"]
    if compositions is not None:
        if required and objective_composition(objective, compositions) is None:
            raise ObjectiveError(
                f"objective.composition must name one of the experiment's compositions "
                f"{compositions} (the objective reads one)"
            )
        if name is not None and name not in compositions:
            raise ObjectiveError(f"objective.composition={name!r} is not one of {compositions}")
    if not 0 < objective["window"] <= 1:
        raise ObjectiveError(
            f"objective.window={objective['window']} must be a share of the run in (0, 1]"
        )
    if metric == "steps_to" and objective["target"] is None:
        raise ObjectiveError(
            "objective.metric=steps_to needs objective.target (points per 1,000 steps)"
        )
    if objective["reach_window"] < 1:
        raise ObjectiveError(f"objective.reach_window={objective['reach_window']} must be >= 1")


def run_value(reward: np.ndarray, objective: dict) -> float:
    """One run's value: (T,) per-step rewards -> the metric (module docstring)."""
    metric = objective["metric"]
    if metric == "reward":
        return float(np.sum(reward, dtype=np.float64))
    if metric == "final_rate":
        tail = max(1, int(round(len(reward) * objective["window"])))
        return float(np.sum(reward[-tail:], dtype=np.float64)) * 1000.0 / tail
    window = min(objective["reach_window"], len(reward))
    reached = first_reach(reward, objective["target"] / 1000.0, window)
    return float(len(reward)) if np.isnan(reached) else reached


def objective_value(out: Path, objective: dict, compositions: list[str], seeds: list[int]):
    """(value, seeds read): the metric's mean over the composition's finished runs of
    `seeds` in `out`. ObjectiveError if none of them is finished."""
    name = objective_composition(objective, compositions)
    wanted = set(seeds)
    values = []
    for run in scan_folder(Path(out)).runs:
        if run.agent != name or run.seed not in wanted:
            continue
        try:
            table = pq.read_table(run.path, columns=["reward"])
        except OSError as err:
            raise ObjectiveError(f"cannot read {run.path}: {err}") from None
        values.append(run_value(table["reward"].to_numpy().astype(np.float64), objective))
    if not values:
        raise ObjectiveError(f"no finished run of {name} in {out} to compute the objective from")
    return float(np.mean(values)), len(values)
