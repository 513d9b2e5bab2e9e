"""Steps to reach a goal task's bar (ReachConfig's `success` and `goals`): how long each
composition takes to reach a success rate (episodic) or a rate of goals reached (lifelong).

A run reaches a success rate X at the first step t >= window at which at least X of the
episodes ending in steps (t - window, t] end at the goal; a window in which no episode
ends has no rate. It reaches G goals per 1,000 steps at the first step t >= window whose
trailing `window` steps hold at least G x window / 1,000 goals (reach.first_reach on the
green column). Both read the runs' columns again, as reach.compute does.
"""

from __future__ import annotations

import html
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow.parquet as pq

import shepherd.report.reach as reaching
from shepherd.harness.store import StoreError, run_dir
from shepherd.report.goals import episode_marks
from shepherd.report.tables import CSV_FLOATS, frame_markdown

#: bar key -> the CSV file its table is written to
FILES = {"success": "reach_success.csv", "goals": "reach_goals.csv"}


def first_success(reset: np.ndarray, success: np.ndarray, share: float, window: int) -> float:
    """(T,) bool columns of one run -> the 1-based step count at which the success rate of
    the episodes ending in the trailing `window` steps first is >= `share` (NaN: never)."""
    if len(reset) < window:
        return np.nan
    ended, won, _ = episode_marks(reset, success)
    n = reaching.window_sums(ended, window)
    k = reaching.window_sums(won, window)
    # compare counts, with a hair of slack so a rate at exactly the bar counts despite rounding
    hits = np.flatnonzero((n > 0) & (k >= share * n - 1e-9 * np.maximum(n, 1)))
    return float(hits[0] + window) if len(hits) else np.nan


def first_goals(green: np.ndarray, goals: float, window: int) -> float:
    """(T,) goals reached per step -> the 1-based step count at which the trailing
    `window` steps first hold `goals` per 1,000 steps (NaN: never)."""
    return reaching.first_reach(np.asarray(green, np.float64), goals / 1000.0, window)


def _steps(folder: Path, agent: str, seed: int, key: str, bar: float, window: int):
    """One run's steps to reach, and its length."""
    path = run_dir(folder, agent, seed) / "steps.parquet"
    if key == "success":
        table = pq.read_table(path, columns=["reset", "success"])
        reset = table["reset"].to_numpy()
        return first_success(reset, table["success"].to_numpy(), bar, window), len(reset)
    green = pq.read_table(path, columns=["green"])["green"].to_numpy()
    return first_goals(green, bar, window), len(green)


def steps_of(
    folder: Path, seeds_of: dict[str, list[int]], key: str, bar: float, window: int
) -> dict[str, tuple[np.ndarray, int]]:
    """Per composition: (S,) each seed's steps to reach the bar (NaN: never), and the runs'
    length."""
    found = {}
    for name, seeds in seeds_of.items():
        each = [_steps(folder, name, s, key, bar, window) for s in seeds]
        found[name] = np.array([f[0] for f in each]), each[0][1]
    return found


def table(
    found: dict[str, tuple[np.ndarray, int]], rng: np.random.Generator, resamples: int
) -> pd.DataFrame:
    """Per composition (found: `steps_of`'s): reach.row's columns, with `never` (seeds that
    do not reach the bar) and the median steps of the seeds that do."""
    rows = []
    for name, (steps, budget) in found.items():
        base = reaching.row(name, steps, budget, rng, resamples)
        hit = steps[np.isfinite(steps)]
        rows.append(
            {
                **{k: base[k] for k in ("composition", "seeds", "reached")},
                "never": len(steps) - len(hit),
                **{k: base[k] for k in ("steps_mean", "ci_low", "ci_high")},
                "steps_median": float(np.median(hit)) if len(hit) else np.nan,
                **{k: base[k] for k in ("steps_min", "steps_max", "budget")},
            }
        )
    return pd.DataFrame(rows)


def title(key: str, bar: float) -> str:
    if key == "success":
        return f"Steps to reach {100 * bar:g}% success"
    return f"Steps to reach {bar:g} goals per 1,000 steps"


def caption(key: str, bar: float, window: int) -> str:
    what = (
        f"at least {100 * bar:g}% of the episodes ending in the trailing {window:,} steps "
        "end at the goal (success at their last step)"
        if key == "success"
        else f"the trailing {window:,} steps hold at least {bar:g} goals reached per 1,000 steps"
    )
    return (
        f"Steps to reach: the first step (at least {window:,}) at which {what}. Mean over the "
        "seeds that reach it within the budget (95% bootstrap CI) and their median; `never` "
        "counts the seeds that do not."
    )


def refuse_misplaced(folder: Path, given: dict, goal_task: bool) -> None:
    """StoreError if `given` (reach.options' merged keys) sets a goal bar for a folder
    that is not a goal task's."""
    for key in FILES:
        if given.get(key) is not None and not goal_task:
            raise StoreError(
                f"reach: experiment.reach.{key} scores a goal task (env=pointmaze or "
                f"pointmass); {folder} holds no goal task's runs"
            )


def sections(
    folder: Path,
    seeds_of: dict[str, list[int]],
    given: dict,
    goal_task: bool,
    rng: np.random.Generator,
    resamples: int,
    out: Path,
    beside=None,
) -> tuple[list[str], str]:
    """The report's markdown lines and HTML for the goal bars set in `given` (reach.options'
    merged keys), writing out/reach_success.csv and out/reach_goals.csv; StoreError if a
    bar is set for a folder that is not a goal task's. `beside` as in reach.sections,
    called after each table with its CSV's stem."""
    refuse_misplaced(folder, given, goal_task)
    lines, page = [], ""
    for key, name in FILES.items():
        bar = given.get(key)
        if bar is None:
            continue
        found = steps_of(folder, seeds_of, key, float(bar), given["window"])
        frame = table(found, rng, resamples)
        frame.to_csv(Path(out) / name, index=False, float_format=CSV_FLOATS)
        head, text = title(key, float(bar)), caption(key, float(bar), given["window"])
        lines += [f"## {head}", "", frame_markdown(frame), "", text, ""]
        page += (
            f"<h2>{html.escape(head)}</h2>{frame.round(2).to_html(index=False)}"
            f"<p>{html.escape(text)}</p>"
        )
        if beside is not None:
            more, more_html = beside(Path(name).stem, head, {k: v[0] for k, v in found.items()})
            lines, page = lines + more, page + more_html
    return lines, page
