"""The report's tables: per composition with confidence intervals, and each Multi-Shepherd
against the sum of its components."""

from __future__ import annotations

import re

import numpy as np
import pandas as pd

from shepherd.report.load import Run
from shepherd.report.stats import (
    bootstrap_mean_ci,
    difference_of_sums,
    probability_of_improvement,
    stratified_bootstrap_ci,
)

#: The report's CSV numbers: 10 significant digits, so float noise (40.849999999999994) is
#: written as the value it stands for (40.85)
CSV_FLOATS = "%.10g"


def natural_key(name: str) -> list:
    """Sort key that puts N3 before N23 (numbers compared as numbers)."""
    return [int(part) if part.isdigit() else part for part in re.split(r"(\d+)", name)]


def groups_of(runs: list[Run]) -> dict[str, list[Run]]:
    out: dict[str, list[Run]] = {}
    for r in sorted(runs, key=lambda r: (natural_key(r.agent), r.seed)):
        out.setdefault(r.agent, []).append(r)
    return out


def components_of(name: str, groups: dict[str, list[Run]]) -> list[str] | None:
    """The single-Shepherd compositions a multi-shepherd is made of, if all are present
    (in its own results folder, when a report compares several)."""
    agent = groups[name][0].config.get("agent", {})
    if agent.get("kind") != "multi":
        return None
    found = []
    for n in agent.get("resolutions", []):
        match = [
            g
            for g, runs in groups.items()
            if runs[0].source == groups[name][0].source
            and runs[0].config.get("agent", {}).get("kind") == "shepherd"
            and runs[0].config["agent"].get("resolutions") == [n]
        ]
        if not match:
            return None
        found.append(match[0])
    return found


def summary_table(
    groups: dict[str, list[Run]], rng: np.random.Generator, resamples: int
) -> pd.DataFrame:
    rows = []
    for name, runs in groups.items():
        mean, low, high = bootstrap_mean_ci(np.array([[r.total] for r in runs]), rng, resamples)
        rows.append(
            {
                "composition": name,
                "seeds": len(runs),
                "total_reward": mean[0],
                "ci_low": low[0],
                "ci_high": high[0],
                "reward_per_1000_last_10pct": np.mean([r.late_rate for r in runs]),
                "green": np.mean([r.green for r in runs]),
                "red": np.mean([r.red for r in runs]),
                "board_resets": np.mean([r.resets for r in runs]),
                "steps_to_first_reset": np.nanmean([r.first_reset for r in runs])
                if any(np.isfinite(r.first_reset) for r in runs)
                else np.nan,
                "wall_seconds": np.nanmean([r.wall for r in runs])
                if any(np.isfinite(r.wall) for r in runs)
                else np.nan,
            }
        )
    return pd.DataFrame(rows)


def _summed_components(parts: list[list[Run]]) -> tuple[np.ndarray, np.ndarray]:
    """Per seed present in every component: the sum of totals (S,) and of rate curves (S, P)."""
    seeds = sorted(set.intersection(*({r.seed for r in runs} for runs in parts)))
    by_seed = [{r.seed: r for r in runs} for runs in parts]
    totals = np.array([sum(d[s].total for d in by_seed) for s in seeds])
    rates = np.array([sum(d[s].rate for d in by_seed) for s in seeds])
    return totals, rates


def comparisons(
    groups: dict[str, list[Run]], rng: np.random.Generator, resamples: int
) -> list[dict]:
    """For each multi-shepherd with its components present: difference and P(improvement)."""
    found = []
    for name in groups:
        parts = components_of(name, groups)
        if not parts:
            continue
        multi = np.array([r.total for r in groups[name]])
        strata = [multi] + [np.array([r.total for r in groups[p]]) for p in parts]
        diff = stratified_bootstrap_ci(strata, difference_of_sums, rng, resamples)
        summed, _ = _summed_components([groups[p] for p in parts])
        poi = stratified_bootstrap_ci(
            [multi, summed], lambda g: probability_of_improvement(g[0], g[1]), rng, resamples
        )
        # the same for the reward rate at the end (per 1,000 steps, last 10% of the runs):
        # a Multi-Shepherd that starts slower can still earn more per step by then
        late = [np.array([r.late_rate for r in groups[n]]) for n in [name] + parts]
        late_diff = stratified_bootstrap_ci(late, difference_of_sums, rng, resamples)
        found.append(
            {
                "multi": name,
                "components": " + ".join(parts),
                "difference": diff[0],
                "difference_ci": diff[1:],
                "probability_of_improvement": poi[0],
                "poi_ci": poi[1:],
                "late_difference": late_diff[0],
                "late_difference_ci": late_diff[1:],
            }
        )
    return found


def frame_markdown(frame: pd.DataFrame) -> str:
    """A table as markdown (plain text in a code block without `tabulate`)."""
    frame = frame.round(2)
    return (
        frame.to_markdown(index=False)
        if _has_tabulate()
        else "```\n" + frame.to_string(index=False) + "\n```"
    )


def _has_tabulate() -> bool:
    try:
        import tabulate  # noqa: F401
    except ImportError:
        return False
    return True
