"""Recovery after a run's events (shepherd/lifelong/events.py): how long each composition
takes to score again at the rate it scored before an event, and what the dip costs.

For a run and an event at step s (row s is the first step played under it): the pre-event
rate is the mean score per step over the `before` steps preceding s (fewer if the run or
the previous event is nearer); the run has recovered after k steps, k the smallest
multiple of `stride` such that the mean score over [s + k, s + k + window) is at least
`share` of the pre-event rate, the window ending by the next event or the run's end;
"never" if none does. The reward lost is the sum over [s, s + k) of (pre-event rate -
score), over [s, next event or end) for a run that never recovers. The score is the reward
(WaterWorld) or the goals reached (the `green` column, goal tasks).
"""

from __future__ import annotations

import html
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow.parquet as pq

from shepherd.harness.store import StoreError, run_dir
from shepherd.lifelong.events import Event
from shepherd.report.figures import events_of
from shepherd.report.goals import mean_ci
from shepherd.report.stats import bootstrap_mean_ci, seeds_label
from shepherd.report.tables import CSV_FLOATS, frame_markdown

DEFAULTS = {"window": 2000, "before": 10000, "share": 0.9, "stride": 100}
FIGURE = "rate_around_events.png"


def options(given: dict | None) -> dict:
    """The recovery options: `given`'s (None: not given), the rest DEFAULTS; StoreError
    naming a bad one (window, before, stride positive integers; share in (0, 1])."""
    from shepherd.checks import positive_int, share

    merged = {**DEFAULTS, **{k: v for k, v in (given or {}).items() if v is not None}}
    try:
        for key in ("window", "before", "stride"):
            positive_int(f"recovery.{key}", merged[key])
        share("recovery.share", merged["share"])
    except ValueError as err:
        raise StoreError(f"recovery: {err}") from None
    return merged


@dataclass
class Recovery:
    """One run's recovery after one event (rates in points per step)."""

    pre: float  # the pre-event rate (NaN: no step before the event to take it over)
    after: float  # the rate over the first `window` steps after it (fewer if cut)
    steps: float  # k, steps to recover (NaN: never, or no bar)
    lost: float  # reward lost over the recovery (NaN: no bar)
    status: str  # "recovered", "never" or "n/a" (pre-event rate <= 0: no bar)


def recover(score: np.ndarray, step: int, start: int, end: int, opts: dict) -> Recovery:
    """(T,) score per step -> the recovery after the event at `step`, with the pre-event
    rate taken from `start` (the previous event, or 0) on and the search ending at `end`
    (the next event, or T)."""
    csum = np.concatenate([[0.0], np.cumsum(score, dtype=np.float64)])
    window, lo = opts["window"], max(start, step - opts["before"])
    pre = (csum[step] - csum[lo]) / (step - lo) if step > lo else np.nan
    cut = min(step + window, end)
    after = (csum[cut] - csum[step]) / (cut - step)
    if not pre > 0:  # NaN too: 90% of nothing is no bar
        return Recovery(pre, after, np.nan, np.nan, "n/a")
    starts = step + np.arange(0, max(end - step - window + 1, 0), opts["stride"])
    sums = csum[starts + window] - csum[starts]
    # compare sums, with a hair of slack so a rate at exactly the bar counts despite rounding
    hits = np.flatnonzero(sums >= opts["share"] * pre * window - 1e-9 * window)
    stop = int(starts[hits[0]]) if len(hits) else end
    lost = (stop - step) * pre - (csum[stop] - csum[step])
    if len(hits):
        return Recovery(pre, after, float(stop - step), lost, "recovered")
    return Recovery(pre, after, np.nan, lost, "never")


def run_recoveries(score: np.ndarray, events: list[Event], opts: dict) -> list[Recovery]:
    """(T,) score -> one Recovery per event (events in step order): each event's pre-event
    window starts at the previous event, its search ends at the next."""
    steps = [e.step for e in events]
    return [
        recover(
            score,
            s,
            max([p for p in steps if p < s], default=0),
            min([n for n in steps if n > s], default=len(score)),
            opts,
        )
        for s in steps
    ]


def scores(folder: Path, agent: str, seed: int, goal_task: bool) -> np.ndarray:
    """(T,) one run's score per step, read again from its steps file (the report keeps
    only sampled curves): the goals reached (goal tasks) or the reward."""
    column = "green" if goal_task else "reward"
    path = run_dir(folder, agent, seed) / "steps.parquet"
    return pq.read_table(path, columns=[column])[column].to_numpy().astype(np.float64)


def row(name: str, event: Event, found: list[Recovery], rng, resamples: int) -> dict:
    """One composition's row for one event, over its seeds' recoveries."""
    status = [r.status for r in found]
    steps = np.array([r.steps for r in found])
    hit = steps[np.isfinite(steps)]
    mean, low, high = mean_ci(steps, rng, resamples)
    lost = mean_ci([r.lost for r in found], rng, resamples)
    return {
        "composition": name,
        "event": event.label,
        "scope": event.scope,
        "step": event.step,
        "seeds": len(found),
        "pre_per_1000": 1000.0 * float(np.nanmean([r.pre for r in found]))
        if any(np.isfinite(r.pre) for r in found)
        else np.nan,
        "after_per_1000": 1000.0 * float(np.mean([r.after for r in found])),
        "recovered": status.count("recovered"),
        "never": status.count("never"),
        "no_bar": status.count("n/a"),
        "steps_mean": mean,
        "ci_low": low,
        "ci_high": high,
        "steps_median": float(np.median(hit)) if len(hit) else np.nan,
        "lost_mean": lost[0],
        "lost_ci_low": lost[1],
        "lost_ci_high": lost[2],
    }


def around(score: np.ndarray, step: int, opts: dict, smooth: int, points: int):
    """(T,) score -> (steps, rate): the trailing `smooth`-step mean at up to `points`
    steps of [step - before, step + 3 window], clipped to the run; NaN before the first
    full window, as on the report's curves."""
    from shepherd.report.load import _full_windows

    lo = max(0, step - opts["before"])
    hi = min(len(score), step + 3 * opts["window"] + 1)
    at = np.unique(np.linspace(lo, hi - 1, min(points, hi - lo)).round().astype(int))
    return at, _full_windows(score, smooth, at)


def first_event(events: list[Event]) -> Event | None:
    """The event the figure centres on: the first task event (every composition plays it,
    so their curves compare), else the earliest agent event; None without events."""
    tasks = [e for e in events if e.scope == "task"]
    return min(tasks or events, key=lambda e: e.step, default=None)


@dataclass
class Found:
    """The recoveries of every composition with events, and the curves around `first`."""

    table: pd.DataFrame
    first: Event | None  # first_event of the folder's events
    curves: dict  # composition -> (steps (P,), (S, P) smoothed rates) around `first`


def compute(folder, groups, goal_task, opts, rng, resamples, smooth=1000) -> Found:
    """Read each run's score once: its recoveries after its composition's events and,
    for WaterWorld, its rate around the folder's first_event."""
    events = {name: events_of(runs) for name, runs in groups.items()}
    first = first_event([e for es in events.values() for e in es])
    rows, curves = [], {}
    for name, runs in groups.items():
        if not events[name] and (goal_task or first is None):
            continue
        per_run, rates = [], []
        for r in runs:
            score = scores(folder, name, r.seed, goal_task)
            per_run.append(run_recoveries(score, events[name], opts))
            if not goal_task:
                at, rate = around(score, first.step, opts, smooth, 400)
                rates.append(rate)
        if rates:  # seeds of one composition share a length, so their steps
            curves[name] = (at, np.array(rates))
        for i, event in enumerate(events[name]):
            rows.append(row(name, event, [found[i] for found in per_run], rng, resamples))
    return Found(pd.DataFrame(rows), first, curves)


def plot_around(found: Found, groups, opts: dict, smooth: int, rng, resamples, path: Path):
    """Per composition, its reward rate around `found.first` (mean over seeds, 95%
    bootstrap band), with every event's marker in the range; returns the marks drawn."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from shepherd.report.figures import (
        _ordered,
        _style,
        colours_of,
        draw_events,
        event_marks_of,
        save,
        set_title,
    )

    fig, ax = plt.subplots(figsize=(8, 4.8), dpi=110)
    colours = colours_of(groups)
    for name in [n for n in _ordered(groups) if n in found.curves]:
        at, rates = found.curves[name]
        mean, low, high = bootstrap_mean_ci(rates, rng, resamples)
        style = _style(groups[name], colours[name])
        ax.plot(at, mean, label=f"{name} ({seeds_label(len(rates))})", **style)
        if len(rates) > 1:
            ax.fill_between(at, low, high, color=style["color"], alpha=0.18, lw=0)
    lo, hi = ax.get_xlim()
    marks = [m for m in event_marks_of(groups, colours) if lo <= m[0] <= hi]
    draw_events(ax, marks)
    ax.set_xlabel("time step")
    ax.set_ylabel("reward per time step")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower left")
    drawn = {n: rates for n, (_, rates) in found.curves.items()}  # (S, P) each: S seeds
    title = f"Per-step reward around {found.first.label} (mean over the last {smooth:,} steps)"
    set_title(ax, title, drawn, width=88, fontsize=9)
    fig.tight_layout()
    save(fig, path)
    plt.close(fig)
    return marks


def caption(opts: dict, goal_task: bool) -> str:
    score = "goals reached" if goal_task else "reward"
    return (
        f"Per run and event at step s: the pre-event rate is the mean {score} per step over "
        f"the {opts['before']:,} steps before s (fewer if the run or the previous event is "
        f"nearer); the rate after is over [s, s + {opts['window']:,}). Steps to recover: the "
        f"smallest k (a multiple of {opts['stride']:,}) whose window [s + k, s + k + "
        f"{opts['window']:,}) scores at least {100 * opts['share']:g}% of the pre-event rate, "
        "within the run and before the next event; mean over the seeds that recover (95% "
        "bootstrap CI) and their median; `never` counts the seeds that do not. Lost: the sum "
        "over [s, s + k) of (pre-event rate - score), mean over the seeds with a bar (95% "
        "bootstrap CI); for a seed that never recovers it runs to the next event or the run's "
        "end. `no_bar`: seeds whose pre-event rate is <= 0, so that a share of it is no bar "
        "to recover to: their recovery is n/a and they are left out of the means."
    )


def notes(frame: pd.DataFrame) -> list[str]:
    """A line per row where no seed has a bar (recovery n/a)."""
    return [
        f"- {r.composition}, {r.event}: recovery n/a (pre-event rate "
        f"{r.pre_per_1000:.2f} per 1,000 steps, not above 0)"
        for r in frame.itertuples()
        if r.no_bar == r.seeds
    ]


def sections(
    folder: Path,
    groups: dict,
    goal_task: bool,
    given: dict | None,
    rng: np.random.Generator,
    resamples: int,
    out: Path,
    smooth: int = 1000,
) -> tuple[list[str], str, list[str]]:
    """The report's markdown lines, HTML and figure names for the recovery after events
    (all empty for a folder without events), writing out/recovery.csv and, for WaterWorld,
    out/rate_around_events.png."""
    opts = options(given)
    found = compute(folder, groups, goal_task, opts, rng, resamples, smooth)
    if found.first is None:
        return [], "", []
    found.table.to_csv(Path(out) / "recovery.csv", index=False, float_format=CSV_FLOATS)
    figures = []
    if found.curves:
        plot_around(found, groups, opts, smooth, rng, resamples, Path(out) / FIGURE)
        figures.append(FIGURE)
    text, extra = caption(opts, goal_task), notes(found.table)
    lines = ["## Recovery after events", "", frame_markdown(found.table), "", text, ""]
    lines += extra + ([""] if extra else [])
    items = "".join(f"<li>{html.escape(n[2:])}</li>" for n in extra)
    page = (
        f"<h2>Recovery after events</h2>{found.table.round(2).to_html(index=False)}"
        f"<p>{html.escape(text)}</p>" + (f"<ul>{items}</ul>" if items else "")
    )
    return lines, page, figures
