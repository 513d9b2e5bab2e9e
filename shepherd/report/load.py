"""A results folder's finished runs, each reduced at once to a few numbers and two curves
(and a goal task's scores and curves, shepherd/report/goals.py).

Runs are read one at a time, only the needed columns, and reduced to totals and curves
sampled at `points` steps, so 400 runs x 150,000 steps fit in little memory.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq

from shepherd.harness.store import (
    StoredRun,
    StoreError,
    check_one_config,
    is_goal_task,
    scan_folder,
)
from shepherd.report.goals import GoalRun, reduce_goal
from shepherd.report.stats import (
    moving_average,
)


@dataclass
class Run:
    """One run reduced: totals and curves sampled at the report's points."""

    agent: str
    seed: int
    config: dict
    steps: int
    total: float
    green: int
    red: int
    resets: int
    first_reset: float  # steps to the first board reset (NaN if none)
    late_rate: float  # reward per 1,000 steps over the last 10% of the run
    wall: float
    cumulative: np.ndarray = field(repr=False)  # (P,) cumulative reward at the points
    rate: np.ndarray = field(repr=False)  # (P,) smoothed per-step reward at the points
    goal: GoalRun | None = field(default=None, repr=False)  # a goal task's scores
    meta: dict = field(default_factory=dict, repr=False)  # _run.json: versions, kernels, ...
    source: str = ""  # the results folder's label in a report over several folders


@dataclass
class Loaded:
    runs: list[Run]
    left_out: list[tuple[str, str]]  # (path, why)
    points: np.ndarray  # (P,) step numbers the curves are sampled at (1-based counts)


def _reduce(stored: StoredRun, window: int, points: int) -> Run:
    goal_task = is_goal_task(stored.config.get("env"))
    columns = ["reward", "green", "red", "reset"] + (["success"] if goal_task else [])
    table = pq.read_table(stored.path, columns=columns)
    reward = table["reward"].to_numpy().astype(np.float64)
    reset = table["reset"].to_numpy()
    t = len(reward)
    at = np.unique(np.linspace(0, t - 1, min(points, t)).round().astype(int))
    resets = np.flatnonzero(reset)
    tail = reward[t - max(1, t // 10) :]
    return Run(
        agent=stored.agent,
        seed=stored.seed,
        config=stored.config,
        steps=t,
        total=float(reward.sum()),
        green=int(table["green"].to_numpy().sum()),
        red=int(table["red"].to_numpy().sum()),
        resets=len(resets),
        first_reset=float(resets[0] + 1) if len(resets) else np.nan,
        late_rate=1000.0 * float(tail.mean()),
        wall=float(stored.meta.get("wall_seconds", np.nan)),
        cumulative=np.cumsum(reward)[at],
        rate=_full_windows(reward, window, at),
        goal=reduce_goal(
            reward,
            table["green"].to_numpy(),
            reset,
            table["success"].to_numpy(),
            window,
            at,
        )
        if goal_task
        else None,
        meta=stored.meta,
    )


def _full_windows(reward: np.ndarray, window: int, at: np.ndarray) -> np.ndarray:
    """The smoothed reward at the points; NaN until the first full window (a mean over a
    handful of early steps would draw a meaningless spike)."""
    rate = moving_average(reward, window)[at]
    rate[at < window - 1] = np.nan
    return rate


def _lacks_success(stored: StoredRun) -> bool:
    """A goal task's run without the success column (the store checks a goal task's columns
    only where present)."""
    return is_goal_task(stored.config.get("env")) and (
        "success" not in pq.read_schema(stored.path).names
    )


def load(folder: Path, window: int = 1000, points: int = 500) -> Loaded:
    """Reduce every finished run of a results folder (`shepherd.harness.store.scan`, the same
    runs `read_results` reads); list what was left out and why, the stray files under
    runs/ (`shepherd.harness.store.strays`) among them."""
    folder = Path(folder)
    if not (folder / "runs").is_dir():
        raise StoreError(f"{folder}: no runs here (expected runs/agent=<name>/seed=<s>/)")
    found = scan_folder(folder)
    if not found.runs:
        raise StoreError(
            f"{folder}: no valid runs"
            + (
                "; left out: " + "; ".join(f"{p} ({why})" for p, why in found.left_out)
                if found.left_out
                else ""
            )
        )
    check_one_config(found, folder)
    lacking = [_lacks_success(r) for r in found.runs]  # one schema read per run
    usable = [r for r, lacks in zip(found.runs, lacking) if not lacks]
    left_out = found.left_out + [
        (str(r.directory), "steps.parquet: a goal task's run without the success column")
        for r, lacks in zip(found.runs, lacking)
        if lacks
    ]
    left_out += found.strays  # files no run holds, which other tools would read (or fail on)
    if not usable:
        raise StoreError(f"{folder}: no valid runs; left out: {left_out}")
    kept = [_reduce(stored, window, points) for stored in usable]
    steps = max(r.steps for r in kept)
    at = np.unique(np.linspace(0, steps - 1, min(points, steps)).round().astype(int))
    return Loaded(kept, left_out, at + 1)
