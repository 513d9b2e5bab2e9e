"""Steps to reach a reference reward rate: how long each composition takes to play as well
as a reference composition plays at a given step (sample efficiency, issue 7).

The reference rate is the mean over the reference's seeds of its reward per step over the
`window` steps up to `step`; a run reaches it at the first step t >= window whose trailing
`window`-step mean reward is at least that rate. A window much longer than the report's
1,000 steps keeps a noisy curve from "reaching" by luck (the difference of two Poisson
catch counts has a standard deviation of about 5 points per 1,000 steps here).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow.parquet as pq

from shepherd.harness.store import StoreError, run_dir
from shepherd.report.stats import bootstrap_mean_ci


@dataclass
class Reach:
    """The reference and, per composition, each seed's steps to reach (NaN: never)."""

    reference: str
    step: int
    window: int
    rate: float  # the reference rate, points per step
    steps: dict[str, np.ndarray]  # composition -> (S,) 1-based step counts or NaN
    budget: dict[str, int]  # composition -> its runs' length


def window_sums(reward: np.ndarray, window: int) -> np.ndarray:
    """(T,) rewards -> (T - window + 1,) sums over steps [t - window + 1, t], t = window-1.."""
    csum = np.concatenate([[0.0], np.cumsum(reward, dtype=np.float64)])
    return csum[window:] - csum[:-window]


def reference_rate(rewards: list[np.ndarray], step: int, window: int) -> float:
    """Mean over runs of the reward per step over steps (step - window, step] (1-based)."""
    if not window <= step <= min(len(r) for r in rewards):
        raise ValueError(
            f"the reference step {step} must be at least the window {window} "
            f"and at most the runs' length {min(len(r) for r in rewards)}"
        )
    return float(
        np.mean([np.sum(r[step - window : step], dtype=np.float64) / window for r in rewards])
    )


def first_reach(reward: np.ndarray, rate: float, window: int) -> float:
    """The 1-based step count at which the trailing `window`-step mean reward first is
    >= `rate` (NaN if it never is within the run)."""
    if len(reward) < window:
        return np.nan
    # compare sums, with a hair of slack so a run at exactly the rate counts despite rounding
    hits = np.flatnonzero(window_sums(reward, window) >= rate * window - 1e-9 * window)
    return float(hits[0] + window) if len(hits) else np.nan


def _rewards(folder: Path, agent: str, seeds: list[int]) -> list[np.ndarray]:
    return [
        pq.read_table(run_dir(folder, agent, s) / "steps.parquet", columns=["reward"])["reward"]
        .to_numpy()
        .astype(np.float64)
        for s in seeds
    ]


def compute(
    folder: Path, seeds_of: dict[str, list[int]], reference: str, step: int, window: int
) -> Reach:
    """Read the reward column of every run again (the report keeps only sampled curves).

    Args:
        folder: the results folder.
        seeds_of: composition -> the seeds of its valid runs.
        reference, step, window: as ReachConfig.
    """
    if reference not in seeds_of:
        raise StoreError(
            f"reach reference {reference!r} has no valid runs in {folder}; "
            f"compositions: {sorted(seeds_of)}"
        )
    try:
        rate = reference_rate(_rewards(folder, reference, seeds_of[reference]), step, window)
    except ValueError as err:
        raise StoreError(f"reach: {err}") from None
    steps, budget = {}, {}
    for name, seeds in seeds_of.items():
        rewards = _rewards(folder, name, seeds)
        steps[name] = np.array([first_reach(r, rate, window) for r in rewards])
        budget[name] = len(rewards[0])
    return Reach(reference, step, window, rate, steps, budget)


def row(
    name: str, steps: np.ndarray, budget: int, rng: np.random.Generator, resamples: int
) -> dict:
    """One composition's row: seeds, how many reached, the mean steps over those (95%
    bootstrap CI), the fastest and slowest seed, the budget. steps: (S,), NaN: never."""
    hit = steps[np.isfinite(steps)]
    mean, low, high = (
        bootstrap_mean_ci(hit[:, None], rng, resamples)
        if len(hit)
        else ([np.nan], [np.nan], [np.nan])
    )
    return {
        "composition": name,
        "seeds": len(steps),
        "reached": len(hit),
        "steps_mean": mean[0],
        "ci_low": low[0],
        "ci_high": high[0],
        "steps_min": hit.min() if len(hit) else np.nan,
        "steps_max": hit.max() if len(hit) else np.nan,
        "budget": budget,
    }


def table(reach: Reach, rng: np.random.Generator, resamples: int) -> pd.DataFrame:
    """Per composition: `row`'s columns."""
    return pd.DataFrame(
        [
            row(name, steps, reach.budget[name], rng, resamples)
            for name, steps in reach.steps.items()
        ]
    )


def caption(reach: Reach) -> str:
    return (
        f"Reference: {reach.reference}'s mean reward rate over steps "
        f"{reach.step - reach.window + 1:,}-{reach.step:,}, {1000 * reach.rate:.2f} points "
        f"per 1,000 steps. Steps to reach: the first step whose trailing {reach.window:,}-"
        f"step reward rate is at least that; mean over the seeds that reach it within the "
        f"budget (95% bootstrap CI), `reached` counts them."
    )


def options(folder: Path, given: dict | None) -> dict:
    """The reach options (ReachConfig's keys): `given`'s, missing keys from the
    experiment.json's `experiment.reach` or the defaults. StoreError naming the key if a
    goal task's bar is out of range (success in (0, 1], goals > 0)."""
    from shepherd.checks import positive_number, share
    from shepherd.harness.store import read_experiment

    stored = (((read_experiment(folder) or {}).get("config") or {}).get("experiment") or {}).get(
        "reach"
    ) or {}
    merged = {
        "reference": None,
        "step": 50000,
        "window": 10000,
        "success": None,
        "goals": None,
        **stored,
        **{k: v for k, v in (given or {}).items() if v is not None},
    }
    for key, check in (("success", share), ("goals", positive_number)):
        try:
            if merged[key] is not None:
                check(f"experiment.reach.{key}", merged[key])
        except ValueError as err:
            raise StoreError(f"reach: {err}") from None
    return merged


def title(reach: Reach) -> str:
    return f"Steps to reach {reach.reference}'s rate at step {reach.step:,}"


def section(reach: Reach, frame: pd.DataFrame) -> list[str]:
    """The report's markdown lines for the steps-to-reach table."""
    from shepherd.report.tables import frame_markdown

    return [
        f"## {title(reach)}",
        "",
        frame_markdown(frame),
        "",
        caption(reach),
        "",
    ]


def section_html(reach: Reach, frame: pd.DataFrame) -> str:
    import html

    return (
        f"<h2>Steps to reach {html.escape(reach.reference)}'s rate at step "
        f"{reach.step:,}</h2>{frame.round(2).to_html(index=False)}"
        f"<p>{html.escape(caption(reach))}</p>"
    )


def sections(
    folder: Path,
    seeds_of: dict[str, list[int]],
    reach: dict | None,
    rng: np.random.Generator,
    resamples: int,
    out: Path,
    beside=None,
) -> tuple[list[str], str]:
    """The report's markdown lines and HTML for the steps to reach (empty without a
    reference), writing out/reach.csv. A reference named in `reach` that cannot be used is
    a StoreError; one configured by the experiment (e.g. in a short smoke run of it) gives
    a note instead. `beside(stem, title, steps)` -> (lines, HTML) of a table to put right
    after it (the core-seconds to reach, shepherd.report.compute), steps: composition ->
    (S,) each seed's steps to reach (NaN: never)."""
    import html

    given = options(folder, reach)
    if not given["reference"]:
        return [], ""
    try:
        result = compute(folder, seeds_of, given["reference"], given["step"], given["window"])
    except StoreError as err:
        if (reach or {}).get("reference"):
            raise
        return (
            ["## Steps to reach", "", f"Not computed: {err}", ""],
            f"<h2>Steps to reach</h2><p>Not computed: {html.escape(str(err))}</p>",
        )
    frame = table(result, rng, resamples)
    frame.to_csv(Path(out) / "reach.csv", index=False)
    lines, page = section(result, frame), section_html(result, frame)
    if beside is not None:
        more, more_html = beside("reach", title(result), result.steps)
        lines, page = lines + more, page + more_html
    return lines, page
