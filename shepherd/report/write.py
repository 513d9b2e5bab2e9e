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
from shepherd.report.figures import plot
from shepherd.report.load import Loaded, load
from shepherd.report.tables import (
    comparisons,
    frame_markdown,
    groups_of,
    summary_table,
)


def write_report(
    folder: Path,
    window: int = 1000,
    points: int = 500,
    resamples: int = 2000,
    seed: int = 0,
    reach: dict | None = None,
) -> Path:
    """Write <folder>/report/ (report.md, report.html, PNG figures, summary.csv, and
    reach.csv when a reach reference is set: `reach` {reference, step, window}, else the
    experiment's `experiment.reach`; see shepherd/report/reach.py).

    The report is built in a hidden temp folder and swapped in whole, so a full disk or a
    kill leaves the previous report as it was. Raises StoreError if it cannot be written.
    """
    folder = Path(folder)
    loaded = load(folder, window, points)
    final = folder / "report"
    for stale in folder.glob(f".report{TEMP_MARK}*"):  # a killed report's (callers lock)
        shutil.rmtree(stale, ignore_errors=True)
    build = folder / f".report{TEMP_MARK}{os.getpid()}"
    try:
        shutil.rmtree(build, ignore_errors=True)
        build.mkdir()
        _write_files(folder, loaded, build, window, resamples, seed, reach)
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
) -> None:
    from shepherd.report import reach as reaching

    groups = groups_of(loaded.runs)
    rng = np.random.default_rng(seed)  # seeded: the same folder gives the same report
    table = summary_table(groups, rng, resamples)
    table.to_csv(out / "summary.csv", index=False)
    found = comparisons(groups, rng, resamples)
    figures = {
        "cumulative_reward.png": ("cumulative", "cumulative reward (points)"),
        "per_step_reward.png": ("rate", "reward per time step"),
    }
    for name, (key, ylabel) in figures.items():
        plot(groups, loaded.points, rng, resamples, key, ylabel, out / name, window)
    extra, extra_html = reaching.sections(
        folder,
        {g: [r.seed for r in runs] for g, runs in groups.items()},
        reach,
        rng,
        resamples,
        out,
    )
    (out / "report.md").write_text(
        _markdown(folder, table, found, loaded.left_out, list(figures), window, extra)
    )
    (out / "report.html").write_text(
        _html(folder, table, found, loaded.left_out, out, figures, extra_html)
    )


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


def _markdown(folder, table, found, left_out, figures, window, extra=()) -> str:
    lines = [f"# Report: {folder}", "", "## Summary", "", frame_markdown(table), ""]
    lines += [
        "Total reward: mean over seeds with a 95% percentile bootstrap interval. Reward per "
        "1,000 steps: over the last 10% of each run.",
        "",
    ]
    if found:
        lines += ["## Multi-Shepherds against the sum of their components", ""]
        lines += _comparison_lines(found) + [
            "",
            "Stratified bootstrap over seeds; probability of improvement as in rliable.",
            "",
        ]
    lines += list(extra)
    lines += ["## Figures", ""] + [f"![{f}]({f})" for f in figures] + [""]
    lines += [f"Per-step reward is smoothed over {window:,} steps.", ""]
    if left_out:
        lines += ["## Left out", ""] + [f"- `{p}`: {why}" for p, why in left_out] + [""]
    return "\n".join(lines)


def _html(folder, table, found, left_out, out, figures, extra: str = "") -> str:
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
