"""A results folder -> report/ (report.md, a self-contained report.html, figures, CSV);
never retrains."""

from __future__ import annotations

import base64
import html
import os
import shutil
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

import shepherd.report.compute as compute  # by path: never through the package's __init__
import shepherd.report.goals as goals
import shepherd.report.provenance as provenance
from shepherd.harness.store import (
    TEMP_MARK,
    StoreError,
)
from shepherd.report.compute_figures import beside_each
from shepherd.report.figures import plot, plot_series
from shepherd.report.load import load
from shepherd.report.provenance import Part
from shepherd.report.stats import FEW_SEEDS, few_seeds
from shepherd.report.tables import (
    CSV_FLOATS,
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
    to: Path | None = None,
) -> Path:
    """Write <folder>/report/ (or `to`): report.md, report.html, the figures as PNG and SVG,
    summary.csv, and reach.csv when a reach reference is set: `reach` {reference, step,
    window}, else the experiment's `experiment.reach`; see shepherd/report/reach.py. A goal
    task's report scores success rates and goals per 1,000 steps (shepherd/report/goals.py),
    with reach_success.csv and reach_goals.csv when `reach`'s success or goals bar is set
    (shepherd/report/reach_goals.py). Runs with events (env.events, agent.events) get
    markers on every curve, recovery.csv and a "Recovery after events" section (`recovery`
    {window, before, share, stride}; shepherd/report/lifelong.py). A Provenance section says
    what ran (shepherd/report/provenance.py). Runs that recorded their compute (_run.json's
    `compute`) get each figure also against the agent's core-seconds (`*_vs_compute.png`),
    the core-seconds per 1,000 steps in summary.csv and, beside each steps-to-reach table,
    the core-seconds to reach (`reach*_core_seconds.csv`; shepherd/report/compute.py).

    The report is built in a hidden temp folder and swapped in whole, so a full disk or a
    kill leaves the previous report as it was. Raises StoreError if it cannot be written.
    """
    from shepherd.report.lifelong import options
    from shepherd.report.reach import options as reach_options
    from shepherd.report.reach_goals import refuse_misplaced

    folder = Path(folder)
    options(recovery)  # a bad option fails before every run is read,
    bars = reach_options(folder, reach)  # a goal bar out of range too,
    part = Part(folder, "", load(folder, window, points))
    goal_task = all(r.goal is not None for r in part.loaded.runs)
    refuse_misplaced(folder, bars, goal_task)  # and a misplaced one before any figure
    final = folder / "report" if to is None else Path(to)
    if to is None:
        for stale in folder.glob(f".report{TEMP_MARK}*"):  # a killed report's (callers lock)
            shutil.rmtree(stale, ignore_errors=True)
    return _swap_in(
        final, lambda build: _write_files([part], build, window, resamples, seed, reach, recovery)
    )


def _swap_in(final: Path, write) -> Path:
    """write(build) into a hidden temp folder beside `final`, then swap it in whole."""
    build = final.parent / f".{final.name}{TEMP_MARK}{os.getpid()}"
    try:
        shutil.rmtree(build, ignore_errors=True)
        build.mkdir(parents=True)
        write(build)
        if final.exists():
            old = final.parent / f".{final.name}{TEMP_MARK}old-{os.getpid()}"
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


def _tables(parts: list[Part], resamples: int, seed: int, goal_task: bool):
    """The summary table and the Multi-Shepherd comparisons, each folder's with its own
    generator seeded `seed` (so its rows are its own report's), and the generator the
    figures go on with (a one-folder report's, as it always was)."""
    tables, found = [], []
    for part in parts:
        groups = groups_of(part.loaded.runs)
        rng = np.random.default_rng(seed)  # seeded: the same folder gives the same report
        if goal_task:
            tables.append(goals.summary_table(groups, rng, resamples))
        else:
            tables.append(summary_table(groups, rng, resamples))
            found += comparisons(groups, rng, resamples)
    return (
        pd.concat(tables, ignore_index=True),
        found,
        rng if len(parts) == 1 else np.random.default_rng(seed),
    )


def _write_files(
    parts: list[Part],
    out: Path,
    window: int,
    resamples: int,
    seed: int,
    reach: dict | None,
    recovery: dict | None = None,
) -> None:
    import shepherd.report.lifelong as lifelong
    import shepherd.report.reach as reaching
    import shepherd.report.reach_goals as reach_goals

    groups = {g: runs for p in parts for g, runs in groups_of(p.loaded.runs).items()}
    points = parts[0].loaded.points
    left_out = [x for p in parts for x in p.loaded.left_out]
    goal_task = all(r.goal is not None for p in parts for r in p.loaded.runs)
    table, found, rng = _tables(parts, resamples, seed, goal_task)
    if goal_task:
        notes = goals.caption(groups)
        curves = _goal_figures(groups, points, rng, resamples, out, window)
        figure_note = f"Curves over a trailing {window:,}-step window" + (
            " (success rates: the episodes ending in it, a window at least one episode long)."
            if goals.episodic(groups)
            else "."
        )
    else:
        notes, figure_note = [SUMMARY_NOTE], f"Per-step reward is smoothed over {window:,} steps."
        curves = _water_figures(window)
        for name, (key, ylabel) in WATER_FIGURES.items():
            plot(groups, points, rng, resamples, key, ylabel, out / name, window)
    # the compute axis draws from its own generator: every number above stays as it was
    spent, compute_rng = compute.usable(groups), np.random.default_rng(seed)
    figures = beside_each(groups, spent, curves, points, compute_rng, resamples, out)
    table = compute.add_summary_columns(table, spent)
    table.to_csv(out / "summary.csv", index=False, float_format=CSV_FLOATS)
    extra, extra_html, around, after = [], "", [], []
    if len(parts) == 1 and not parts[0].label:  # a comparison leaves these to each folder
        folder = parts[0].folder
        seeds_of = {g: [r.seed for r in runs] for g, runs in groups.items()}

        def beside(stem: str, head: str, steps: dict) -> tuple[list[str], str]:
            """The core-seconds to reach, after the steps-to-reach table `head`."""
            path = out / f"{stem}_core_seconds.csv"
            return compute.reach_section(
                head, steps, spent, compute_rng, resamples, stem != "reach", path
            )

        extra, extra_html = reaching.sections(folder, seeds_of, reach, rng, resamples, out, beside)
        more, more_html = reach_goals.sections(
            folder,
            seeds_of,
            reaching.options(folder, reach),
            goal_task,
            rng,
            resamples,
            out,
            beside,
        )
        after, after_html, around = lifelong.sections(
            folder, groups, goal_task, recovery, rng, resamples, out, window
        )
        extra, extra_html = extra + more + after, extra_html + more_html + after_html
        if after:
            figure_note += (
                " Dashed vertical lines mark the runs' events (grey: every composition's; "
                "coloured: one composition's)."
            )
    figures = list(figures) + around
    figure_note += compute.figure_note(groups, spent, goal_task, bool(after))
    lines, provenance_html = provenance.sections(parts)
    page = Page(
        title=str(parts[0].folder) if len(parts) == 1 else ", ".join(str(p.folder) for p in parts),
        notes=notes,
        figure_note=figure_note,
        few=few_seeds_notes(table),
        extra=extra,
        extra_html=extra_html,
        provenance=lines,
        provenance_html=provenance_html,
        compute=compute.summary_notes(spent),
    )
    shown = compute.shown(marked(table), compute.SUMMARY_COLUMNS)
    (out / "report.md").write_text(_markdown(page, shown, found, left_out, figures))
    (out / "report.html").write_text(_html(page, shown, found, left_out, out, figures, goal_task))


def marked(table: pd.DataFrame) -> pd.DataFrame:
    """The table as shown: compositions with fewer than FEW_SEEDS seeds marked (!)."""
    shown = table.copy()
    few = shown["seeds"] < FEW_SEEDS
    shown["composition"] = shown["composition"].where(~few, shown["composition"] + " (!)")
    return shown


def few_seeds_notes(table: pd.DataFrame) -> list[str]:
    """One warning per seed count below FEW_SEEDS, naming its compositions."""
    notes = []
    for n in sorted(set(table["seeds"][table["seeds"] < FEW_SEEDS])):
        names = ", ".join(table["composition"][table["seeds"] == n])
        notes.append(f"(!) {few_seeds(int(n))}: {names}.")
    return notes


#: WaterWorld's figures against steps: file -> (Run attribute, y label)
WATER_FIGURES = {
    "cumulative_reward.png": ("cumulative", "cumulative reward (points)"),
    "per_step_reward.png": ("rate", "reward per time step"),
}


def _water_figures(window: int) -> dict:
    """WaterWorld's figures as `_goal_figures` gives a goal task's: file -> (series, y
    label, title), for the figures against compute."""
    titles = {
        "cumulative": "Cumulative reward",
        "rate": f"Per-step reward (mean over the last {window:,} steps)",
    }
    return {
        name: ([(lambda r, key=key: getattr(r, key), "", None)], ylabel, titles[key])
        for name, (key, ylabel) in WATER_FIGURES.items()
    }


def _goal_figures(groups, points, rng, resamples, out: Path, window: int) -> dict:
    """A goal task's figures: success and touched rates (when there are episodes), goals
    per 1,000 steps, per-step reward; returns them, file -> (series, y label, title)."""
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
    return curves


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


def svg_of(figures) -> list[str]:
    return [str(Path(f).with_suffix(".svg")) for f in figures]


@dataclass
class Page:
    """What a report shows besides its tables: the title, captions and warnings, the
    sections between the comparisons and the figures (reach, recovery) and the Provenance
    section, each as markdown lines and HTML."""

    title: str
    notes: list  # the summary's caption: a paragraph, then "- " items
    figure_note: str
    few: list  # warnings on compositions of few seeds
    extra: list
    extra_html: str
    provenance: list
    provenance_html: str
    compute: list = field(default_factory=list)  # notes on the summary's compute columns


def _markdown(page: Page, table, found, left_out, figures) -> str:
    notes, few = page.notes, [n for note in page.few for n in (note, "")]
    lines = [f"# Report: {page.title}", "", "## Summary", "", frame_markdown(table), ""] + few
    lines += [notes[0], ""] + (list(notes[1:]) + [""] if notes[1:] else [])
    lines += [n for note in page.compute for n in (note, "")]
    if found:
        lines += ["## Multi-Shepherds against the sum of their components", ""]
        lines += _comparison_lines(found) + [
            "",
            "Stratified bootstrap over seeds; probability of improvement as in rliable.",
            "",
        ]
    lines += list(page.extra)
    lines += ["## Figures", ""] + [f"![{f}]({f})" for f in figures] + [""]
    lines += [page.figure_note, f"Each figure is also an SVG: {', '.join(svg_of(figures))}.", ""]
    lines += list(page.provenance)
    if left_out:
        lines += ["## Left out", ""] + [f"- `{p}`: {why}" for p, why in left_out] + [""]
    return "\n".join(lines)


def _html(page: Page, table, found, left_out, out, figures, goal_task: bool) -> str:
    """The page, each table in a box that scrolls when wider than the page; a goal task's
    caption (a paragraph, then "- " items) under the summary table."""
    return boxed(_page_html(page, table, found, left_out, out, figures, goal_task))


def boxed(page: str) -> str:
    """Every <table> of an HTML page inside a <div class="wide">."""
    return page.replace("<table", "<div class='wide'><table").replace("</table>", "</table></div>")


def _page_html(page: Page, table, found, left_out, out, figures, goal_task: bool) -> str:
    notes = page.notes if goal_task else ()
    items = "".join(f"<li>{html.escape(n[2:])}</li>" for n in notes[1:])
    caption = (f"<p>{html.escape(notes[0])}</p>" if notes else "") + (
        f"<ul>{items}</ul>" if items else ""
    )
    few = "".join(f"<p class='warn'>{html.escape(n)}</p>" for n in page.few)
    images = "".join(
        f'<figure><img alt="{n}" src="data:image/png;base64,'
        f'{base64.b64encode((out / n).read_bytes()).decode()}"></figure>'
        for n in figures
    )
    comps = "".join(f"<li>{html.escape(line[2:])}</li>" for line in _comparison_lines(found))
    left = "".join(
        f"<li><code>{html.escape(p)}</code>: {html.escape(why)}</li>" for p, why in left_out
    )
    title = html.escape(page.title)
    return (
        f"<!doctype html><html><head><meta charset='utf-8'><title>Report: "
        f"{title}</title><style>body{{font-family:sans-serif;"
        f"max-width:1200px;margin:2em auto;padding:0 1em}}table{{border-collapse:collapse}}"
        f"td,th{{border:1px solid #ccc;padding:3px 6px;text-align:right}}"
        # a long column name breaks (at any character), and a table wider than the page
        # scrolls in its box instead of running off the page
        f"th{{overflow-wrap:anywhere}}.wide{{overflow-x:auto;max-width:100%}}"
        f".warn{{color:#a33;font-weight:bold}}"
        f"img{{max-width:100%}}</style></head><body><h1>Report: "
        f"{title}</h1><h2>Summary</h2>"
        f"{table.round(2).to_html(index=False)}"
        + few
        + caption
        + "".join(f"<p>{html.escape(n)}</p>" for n in page.compute)
        + (
            f"<h2>Multi-Shepherds against the sum of their components</h2><ul>{comps}</ul>"
            if found
            else ""
        )
        + page.extra_html
        + f"<h2>Figures</h2>{images}"
        + page.provenance_html
        + (f"<h2>Left out</h2><ul>{left}</ul>" if left_out else "")
        + "</body></html>"
    )
