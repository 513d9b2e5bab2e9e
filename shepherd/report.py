"""A results folder -> the paper's figures and a table with confidence intervals; never retrains.

Runs are read one at a time, only the needed columns, and reduced at once to a few numbers
and two curves sampled at `points` steps, so 400 runs x 150,000 steps fit in little memory.
"""

from __future__ import annotations

import base64
import html
import os
import re
import shutil
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow.parquet as pq

from shepherd.stats import (
    bootstrap_mean_ci,
    difference_of_sums,
    moving_average,
    probability_of_improvement,
    stratified_bootstrap_ci,
)
from shepherd.store import (
    TEMP_MARK,
    StoredRun,
    StoreError,
    check_one_config,
    experiment_steps,
    scan,
)

REFERENCE_KINDS = ("random", "greedy")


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


@dataclass
class Loaded:
    runs: list[Run]
    left_out: list[tuple[str, str]]  # (path, why)
    points: np.ndarray  # (P,) step numbers the curves are sampled at (1-based counts)


def _reduce(stored: StoredRun, window: int, points: int) -> Run:
    table = pq.read_table(stored.path, columns=["reward", "green", "red", "reset"])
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
    )


def _full_windows(reward: np.ndarray, window: int, at: np.ndarray) -> np.ndarray:
    """The smoothed reward at the points; NaN until the first full window (a mean over a
    handful of early steps would draw a meaningless spike)."""
    rate = moving_average(reward, window)[at]
    rate[at < window - 1] = np.nan
    return rate


def load(folder: Path, window: int = 1000, points: int = 500) -> Loaded:
    """Reduce every finished run of a results folder (`shepherd.store.scan`, the same
    runs `read_results` reads); list what was left out and why."""
    folder = Path(folder)
    if not (folder / "runs").is_dir():
        raise StoreError(f"{folder}: no runs here (expected runs/agent=<name>/seed=<s>/)")
    found = scan(folder, experiment_steps(folder))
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
    kept = [_reduce(stored, window, points) for stored in found.runs]
    steps = max(r.steps for r in kept)
    at = np.unique(np.linspace(0, steps - 1, min(points, steps)).round().astype(int))
    return Loaded(kept, found.left_out, at + 1)


def natural_key(name: str) -> list:
    """Sort key that puts N3 before N23 (numbers compared as numbers)."""
    return [int(part) if part.isdigit() else part for part in re.split(r"(\d+)", name)]


def groups_of(runs: list[Run]) -> dict[str, list[Run]]:
    out: dict[str, list[Run]] = {}
    for r in sorted(runs, key=lambda r: (natural_key(r.agent), r.seed)):
        out.setdefault(r.agent, []).append(r)
    return out


def components_of(name: str, groups: dict[str, list[Run]]) -> list[str] | None:
    """The single-Shepherd compositions a multi-shepherd is made of, if all are present."""
    agent = groups[name][0].config.get("agent", {})
    if agent.get("kind") != "multi":
        return None
    found = []
    for n in agent.get("resolutions", []):
        match = [
            g
            for g, runs in groups.items()
            if runs[0].config.get("agent", {}).get("kind") == "shepherd"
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
                "wall_seconds": np.nanmean([r.wall for r in runs]),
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


def _plot(groups, points, rng, resamples, key: str, ylabel: str, path: Path, window: int):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 4.8), dpi=110)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    learners = [
        g for g in groups if groups[g][0].config.get("agent", {}).get("kind") not in REFERENCE_KINDS
    ]
    for i, name in enumerate(learners + [g for g in groups if g not in learners]):
        runs = groups[name]
        reference = runs[0].config.get("agent", {}).get("kind") in REFERENCE_KINDS
        curves = np.array([getattr(r, key) for r in runs])
        x = points[: curves.shape[1]]
        mean, low, high = bootstrap_mean_ci(curves, rng, resamples)
        kind = runs[0].config.get("agent", {}).get("kind")
        style = (
            dict(color="0.25", ls="--", lw=1.2)
            if kind == "greedy"
            else dict(color="0.55", ls="-.", lw=1.2)
            if reference
            else dict(color=colours[i % 10], lw=1.6)
        )
        ax.plot(
            x,
            mean,
            label=f"{name} ({len(runs)} seeds)" + (" [reference]" if reference else ""),
            **style,
        )
        if len(runs) > 1:
            ax.fill_between(x, low, high, color=style["color"], alpha=0.18, lw=0)
        parts = components_of(name, groups) if key == "rate" else None
        if parts:
            _, summed = _summed_components([groups[p] for p in parts])
            m, lo, hi = bootstrap_mean_ci(summed, rng, resamples)
            ax.plot(
                x,
                m,
                color=style["color"],
                ls=":",
                lw=1.6,
                label=f"sum of components ({' + '.join(parts)})",
            )
            if len(summed) > 1:
                ax.fill_between(x, lo, hi, color=style["color"], alpha=0.08, lw=0)
    ax.set_xlabel("time step")
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left")
    title = (
        "Cumulative reward"
        if key == "cumulative"
        else f"Per-step reward (mean over the last {window:,} steps)"
    )
    ax.set_title(title + "; bands: 95% bootstrap CI over seeds", fontsize=10)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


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
    experiment's `experiment.reach`; see shepherd/reach.py).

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
    from shepherd import reach as reaching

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
        _plot(groups, loaded.points, rng, resamples, key, ylabel, out / name, window)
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


def frame_markdown(frame: pd.DataFrame) -> str:
    """A table as markdown (plain text in a code block without `tabulate`)."""
    frame = frame.round(2)
    return (
        frame.to_markdown(index=False)
        if _has_tabulate()
        else "```\n" + frame.to_string(index=False) + "\n```"
    )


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


def _has_tabulate() -> bool:
    try:
        import tabulate  # noqa: F401
    except ImportError:
        return False
    return True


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
