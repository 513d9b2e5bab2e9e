"""A results folder -> report/ (report.md, a self-contained report.html, figures, CSV);
never retrains."""

from __future__ import annotations

import base64
import html
import os
import shutil
from pathlib import Path

import numpy as np

from shepherd.harness.store import (
    TEMP_MARK,
    StoreError,
)
from shepherd.report import goals
from shepherd.report.figures import plot, plot_series
from shepherd.report.load import Loaded, load
from shepherd.report.tables import (
    comparisons,
    frame_markdown,
    groups_of,
    summary_table,
)

SUMMARY_NOTE = (
    "Total reward: mean over seeds with a 95% percentile bootstrap interval. Reward per "
    "1,000 steps: over the last 10% of each run."
)


def write_report(
    folder: Path,
    window: int = 1000,
    points: int = 500,
    resamples: int = 2000,
    seed: int = 0,
    reach: dict | None = None,
    recovery: dict | None = None,
) -> Path:
    """Write <folder>/report/ (report.md, report.html, PNG figures, summary.csv, and
    reach.csv when a reach reference is set: `reach` {reference, step, window}, else the
    experiment's `experiment.reach`; see shepherd/report/reach.py). A goal task's report
    scores success rates and goals per 1,000 steps (shepherd/report/goals.py), with
    reach_success.csv and reach_goals.csv when `reach`'s success or goals bar is set
    (shepherd/report/reach_goals.py). Runs with events (env.events, agent.events) get
    markers on every curve, recovery.csv and a "Recovery after events" section (`recovery`
    {window, before, share, stride}; shepherd/report/lifelong.py).

    The report is built in a hidden temp folder and swapped in whole, so a full disk or a
    kill leaves the previous report as it was. Raises StoreError if it cannot be written.
    """
    from shepherd.report.lifelong import options

    folder = Path(folder)
    options(recovery)  # a bad option fails before every run is read
    loaded = load(folder, window, points)
    final = folder / "report"
    for stale in folder.glob(f".report{TEMP_MARK}*"):  # a killed report's (callers lock)
        shutil.rmtree(stale, ignore_errors=True)
    build = folder / f".report{TEMP_MARK}{os.getpid()}"
    try:
        shutil.rmtree(build, ignore_errors=True)
        build.mkdir()
        _write_files(folder, loaded, build, window, resamples, seed, reach, recovery)
        if final.exists():
            old = folder / f".report{TEMP_MARK}old-{os.getpid()}"
            os.replace(final, old)
            os.replace(build, final)
            shutil.rmtree(old)
        else:
            os.replace(build, final)
    except OSError as err:
        raise StoreError(f"cannot write the report to {final}: {err.strerror or err}") from None
    finally:
        shutil.rmtree(build, ignore_errors=True)
    return final


def _write_files(
    folder: Path,
    loaded: Loaded,
    out: Path,
    window: int,
    resamples: int,
    seed: int,
    reach: dict | None,
    recovery: dict | None = None,
) -> None:
    from shepherd.report import lifelong, reach_goals
    from shepherd.report import reach as reaching

    groups = groups_of(loaded.runs)
    rng = np.random.default_rng(seed)  # seeded: the same folder gives the same report
    goal_task = all(r.goal is not None for r in loaded.runs)
    if goal_task:
        table, found = goals.summary_table(groups, rng, resamples), []
        notes = goals.caption(groups)
        figures = _goal_figures(groups, loaded.points, rng, resamples, out, window)
        figure_note = f"Curves over a trailing {window:,}-step window" + (
            " (success rates: the episodes ending in it, a window at least one episode long)."
            if goals.episodic(groups)
            else "."
        )
    else:
        table, found = summary_table(groups, rng, resamples), comparisons(groups, rng, resamples)
        notes, figure_note = [SUMMARY_NOTE], f"Per-step reward is smoothed over {window:,} steps."
        figures = {
            "cumulative_reward.png": ("cumulative", "cumulative reward (points)"),
            "per_step_reward.png": ("rate", "reward per time step"),
        }
        for name, (key, ylabel) in figures.items():
            plot(groups, loaded.points, rng, resamples, key, ylabel, out / name, window)
    table.to_csv(out / "summary.csv", index=False)
    seeds_of = {g: [r.seed for r in runs] for g, runs in groups.items()}
    extra, extra_html = reaching.sections(folder, seeds_of, reach, rng, resamples, out)
    more, more_html = reach_goals.sections(
        folder, seeds_of, reaching.options(folder, reach), goal_task, rng, resamples, out
    )
    after, after_html, around = lifelong.sections(
        folder, groups, goal_task, recovery, rng, resamples, out, window
    )
    extra, extra_html = extra + more + after, extra_html + more_html + after_html
    figures = list(figures) + around
    if after:
        figure_note += (
            " Dashed vertical lines mark the runs' events (grey: every composition's; "
            "coloured: one composition's)."
        )
    (out / "report.md").write_text(
        _markdown(folder, table, found, loaded.left_out, list(figures), extra, notes, figure_note)
    )
    (out / "report.html").write_text(
        _html(
            folder,
            table,
            found,
            loaded.left_out,
            out,
            figures,
            extra_html,
            notes if goal_task else (),
        )
    )


def _goal_figures(groups, points, rng, resamples, out: Path, window: int) -> list[str]:
    """A goal task's figures: success and touched rates (when there are episodes), goals
    per 1,000 steps, per-step reward; returns their file names."""
    curves = {}
    if goals.episodic(groups):
        curves["success_rate.png"] = (
            [(lambda r: r.goal.success, "", None), (lambda r: r.goal.touched, "touched", ":")],
            "share of episodes",
            "Success rate per episode (solid; dotted: the goal touched at any step)",
        )
    curves["goals_per_1000.png"] = (
        [(lambda r: r.goal.goals, "", None)],
        "goals reached per 1,000 steps",
        f"Goals reached per 1,000 steps (over the last {window:,} steps)",
    )
    curves["per_step_reward.png"] = (
        [(lambda r: r.rate, "", None)],
        "reward per time step",
        f"Per-step reward (mean over the last {window:,} steps)",
    )
    for name, (series, ylabel, title) in curves.items():
        plot_series(groups, points, rng, resamples, series, ylabel, title, out / name)
    return list(curves)


def _comparison_lines(found: list[dict]) -> list[str]:
    return [
        f"- {c['multi']} vs {c['components']}: difference in total reward "
        f"{c['difference']:+.1f} (95% CI {c['difference_ci'][0]:+.1f} to "
        f"{c['difference_ci'][1]:+.1f}); probability of improvement "
        f"{c['probability_of_improvement']:.2f} (95% CI {c['poi_ci'][0]:.2f} to "
        f"{c['poi_ci'][1]:.2f}); in reward per 1,000 steps over the last 10% of the "
        f"steps {c['late_difference']:+.1f} (95% CI {c['late_difference_ci'][0]:+.1f} to "
        f"{c['late_difference_ci'][1]:+.1f})"
        for c in found
    ]


def _markdown(folder, table, found, left_out, figures, extra, notes, figure_note) -> str:
    lines = [f"# Report: {folder}", "", "## Summary", "", frame_markdown(table), ""]
    lines += [notes[0], ""] + (list(notes[1:]) + [""] if notes[1:] else [])
    if found:
        lines += ["## Multi-Shepherds against the sum of their components", ""]
        lines += _comparison_lines(found) + [
            "",
            "Stratified bootstrap over seeds; probability of improvement as in rliable.",
            "",
        ]
    lines += list(extra)
    lines += ["## Figures", ""] + [f"![{f}]({f})" for f in figures] + [""]
    lines += [figure_note, ""]
    if left_out:
        lines += ["## Left out", ""] + [f"- `{p}`: {why}" for p, why in left_out] + [""]
    return "\n".join(lines)


def _html(folder, table, found, left_out, out, figures, extra: str = "", notes=()) -> str:
    """The page; `notes` (a goal task's caption: a paragraph, then "- " items) under the
    summary table."""
    items = "".join(f"<li>{html.escape(n[2:])}</li>" for n in notes[1:])
    caption = (f"<p>{html.escape(notes[0])}</p>" if notes else "") + (
        f"<ul>{items}</ul>" if items else ""
    )
    images = "".join(
        f'<figure><img alt="{n}" src="data:image/png;base64,'
        f'{base64.b64encode((out / n).read_bytes()).decode()}"></figure>'
        for n in figures
    )
    comps = "".join(f"<li>{html.escape(line[2:])}</li>" for line in _comparison_lines(found))
    left = "".join(
        f"<li><code>{html.escape(p)}</code>: {html.escape(why)}</li>" for p, why in left_out
    )
    return (
        f"<!doctype html><html><head><meta charset='utf-8'><title>Report: "
        f"{html.escape(str(folder))}</title><style>body{{font-family:sans-serif;"
        f"max-width:1000px;margin:2em auto}}table{{border-collapse:collapse}}"
        f"td,th{{border:1px solid #ccc;padding:3px 6px;text-align:right}}"
        f"img{{max-width:100%}}</style></head><body><h1>Report: "
        f"{html.escape(str(folder))}</h1><h2>Summary</h2>"
        f"{table.round(2).to_html(index=False)}"
        + caption
        + (
            f"<h2>Multi-Shepherds against the sum of their components</h2><ul>{comps}</ul>"
            if found
            else ""
        )
        + extra
        + f"<h2>Figures</h2>{images}"
        + (f"<h2>Left out</h2><ul>{left}</ul>" if left_out else "")
        + "</body></html>"
    )
