"""The paper's figures: cumulative reward (Fig. 3) and smoothed per-step reward (Fig. 4), mean
over seeds with bootstrap bands."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from shepherd.report.stats import (
    bootstrap_mean_ci,
)
from shepherd.report.tables import REFERENCE_KINDS, _summed_components, components_of


def plot(groups, points, rng, resamples, key: str, ylabel: str, path: Path, window: int):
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
