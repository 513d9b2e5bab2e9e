"""The report's curves against the agent's cumulative core-seconds instead of steps (log x:
a tabular agent spends ~1/1,000 of a deep agent's compute), one figure beside each figure
against steps.

A run's curve, sampled at the report's steps, is placed at its cumulative agent
core-seconds there (shepherd.report.compute) and read at a composition's grid of
core-seconds, log-spaced over the range every one of its seeds covers; the line is the
mean over seeds with a 95% bootstrap band, as against steps.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from shepherd.report.compute import Usable
from shepherd.report.figures import _ordered, _style, colours_of, save
from shepherd.report.stats import bootstrap_mean_ci, seeds_label


def name_of(figure: str) -> str:
    """The compute figure beside a steps figure: cumulative_reward.png ->
    cumulative_reward_vs_compute.png."""
    path = Path(figure)
    return f"{path.stem}_vs_compute{path.suffix}"


def on_grid(curves: np.ndarray, at: list[np.ndarray], size: int):
    """Each seed's curve read at one grid of core-seconds.

    Args:
        curves: (S, P) a curve per seed at the report's steps.
        at: S arrays (P,), each seed's cumulative agent core-seconds at those steps.
        size: the grid's length.

    Returns:
        (grid (G,), (S, G) curves), log-spaced from the largest first positive
        core-seconds of the seeds to the smallest last; None if that range is empty.
    """
    firsts = [x[x > 0].min() if (x > 0).any() else np.inf for x in at]
    low, high = max(firsts), min(x[-1] for x in at)
    if not np.isfinite(low) or high <= low:
        return None
    grid = np.geomspace(low, high, size)
    # a window the agent spent no measurable time in gives equal core-seconds: np.interp
    # needs them increasing, so such a point gives way to the last one at that time
    read = []
    for x, y in zip(at, curves):
        keep = np.append(x[1:] > x[:-1], True)
        read.append(np.interp(grid, x[keep], y[keep]))
    return grid, np.array(read)


def plot_compute(
    groups: dict,
    found: Usable,
    points: np.ndarray,
    rng: np.random.Generator,
    resamples: int,
    series,
    ylabel: str,
    title: str,
    path: Path,
) -> list[str]:
    """A figure of `series` against the agent's cumulative core-seconds (log x) per
    composition in `found.runs`, in the colours of the steps figures.

    Args:
        groups: composition -> its runs (every composition: the colours stay those of the
            steps figures).
        found: the compositions with compute and their runs' RunCompute, in run order.
        points: (P,) the steps the curves are sampled at.
        series: (get, label, line style) triples as in figures.plot_series.

    Returns the compositions drawn (with a finite point).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(10, 4.8), dpi=110)
    colours = colours_of(groups)
    drawn = []
    for name in _ordered(groups):
        if name not in found.runs:
            continue
        runs, computes = groups[name], found.runs[name]
        style = _style(runs, colours[name])
        reference = " [reference]" if "ls" in style else ""
        for get, label, ls in series:
            curves = np.array([get(r) for r in runs])
            at = [c.agent_at(points[: curves.shape[1]]) for c in computes]
            gridded = on_grid(curves, at, curves.shape[1])
            if gridded is None:
                continue
            grid, read = gridded
            mean, low, high = bootstrap_mean_ci(read, rng, resamples)
            line = {**style, **({"ls": ls} if ls else {})}
            suffix = f", {label}" if label else ""
            ax.plot(
                grid, mean, label=f"{name} ({seeds_label(len(runs))}){suffix}{reference}", **line
            )
            if len(runs) > 1:
                alpha = 0.06 if ls else 0.15
                ax.fill_between(grid, low, high, color=style["color"], alpha=alpha, lw=0)
            if name not in drawn and np.isfinite(mean).any():
                drawn.append(name)
    if drawn:  # log-scaling axes without a finite point raises (runs shorter than a window)
        ax.set_xscale("log")
    ax.set_xlabel("agent core-seconds, cumulative (process CPU time; log scale)")
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3, which="both")
    if ax.lines:
        ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0)
    ax.set_title(
        f"{title}\nagainst the agent's core-seconds; bands: 95% bootstrap CI over seeds",
        fontsize=10,
    )
    fig.tight_layout()
    save(fig, path)
    plt.close(fig)
    return drawn


def beside_each(groups, found: Usable, curves: dict, points, rng, resamples, out: Path) -> list:
    """The figures against steps (curves: file -> (series, y label, title)), each followed
    by its twin against compute, drawn into `out`, when a composition has compute."""
    figures = []
    for name, (series, ylabel, title) in curves.items():
        figures.append(name)
        if found.runs:
            twin = name_of(name)
            plot_compute(groups, found, points, rng, resamples, series, ylabel, title, out / twin)
            figures.append(twin)
    return figures
