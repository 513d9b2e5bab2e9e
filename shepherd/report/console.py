"""The table shepherd-run prints after a sweep: per composition, the seeds and the mean
total reward with its spread, then the game's counts (WaterWorld's greens and reds; a goal
task's goals reached and, when it has episodes, the share that ended at the goal)."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from shepherd.harness.store import is_goal_task, read_experiment, read_results
from shepherd.report.tables import natural_key

SUCCESS_NOTE = (
    "success: the share of all a composition's episodes that ended at the goal (the "
    "report gives the rate at the end of the runs)"
)


def console_summary(out: Path) -> str:
    """The table as text (`-` where a value is undefined: the spread of one seed, the
    success of a run without a finished episode), then a line per run folder left out."""
    record = read_experiment(out) or {}
    goal_task = is_goal_task((record.get("config") or {}).get("env"))
    counts = ["green", "reset", "success"] if goal_task else ["green", "red"]
    frame = read_results(out, ["reward", *counts])
    if goal_task:  # an episode's win is its last step inside the goal
        frame["won"] = frame["reset"] & frame["success"]
        counts = ["green", "reset", "won"]
    totals = frame.groupby(["agent", "seed"], observed=True)[["reward", *counts]].sum()
    totals = totals.astype(float)
    table = totals.groupby("agent", observed=True).agg(
        seeds=("reward", "size"), reward=("reward", "mean"), sd=("reward", "std")
    )
    if goal_task:
        table["goals"] = totals.groupby("agent", observed=True)["green"].mean()
        episodes = totals["reset"].groupby("agent", observed=True).sum()
        if episodes.any():  # a lifelong run has no episodes
            wins = totals["won"].groupby("agent", observed=True).sum()
            table["success"] = (wins / episodes).where(episodes > 0).round(3)
    else:
        table["green"] = totals.groupby("agent", observed=True)["green"].mean()
        table["red"] = totals.groupby("agent", observed=True)["red"].mean()
    table = table.loc[sorted(table.index, key=natural_key)]
    notes = [SUCCESS_NOTE] if "success" in table else []
    left = [f"left out {path}: {why}" for path, why in frame.attrs.get("left_out", [])]
    return "\n".join([_rounded(table).to_string(na_rep="-")] + notes + left)


def _rounded(table: pd.DataFrame) -> pd.DataFrame:
    """Counts and rewards to one decimal, the success share to three."""
    return table.round({c: 1 for c in table.columns if c != "success"})
