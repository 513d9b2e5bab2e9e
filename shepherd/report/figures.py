"""The paper's figures: cumulative reward (Fig. 3) and smoothed per-step reward (Fig. 4), mean
over seeds with bootstrap bands."""

from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np

from shepherd.harness.events import EventError, run_events
from shepherd.harness.kinds import REFERENCE_KINDS
from shepherd.harness.store import StoreError
from shepherd.lifelong.events import Event
from shepherd.report.stats import (
    bands_note,
    bootstrap_mean_ci,
    seeds_label,
)
from shepherd.report.tables import _summed_components, components_of


def _ordered(groups) -> list[str]:
    """The learners first, then the reference lines (random, greedy)."""
    learners = [
        g for g in groups if groups[g][0].config.get("agent", {}).get("kind") not in REFERENCE_KINDS
    ]
    return learners + [g for g in groups if g not in learners]


def colours_of(groups) -> dict[str, str]:
    """composition -> its line colour, in the order the figures draw them."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cycle = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    return {name: cycle[i % len(cycle)] for i, name in enumerate(_ordered(groups))}


def events_of(runs) -> list[Event]:
    """The events of a composition's runs (their shared config), in step order; StoreError
    naming the run if its config's events are malformed."""
    try:
        return run_events(runs[0].config)
    except EventError as err:
        raise StoreError(f"runs/agent={runs[0].agent}: {err}") from None


def event_marks_of(groups, colours: dict[str, str]) -> list[tuple[int, str, str]]:
    """(step, label, colour) of every event of the compositions drawn, by step: an event
    every composition has (a task event) once in grey, another in its composition's colour
    (one composition's agent event; a mark shared by some compositions only is grey too)."""
    owners: dict[tuple[int, str], list[str]] = {}
    for name, runs in groups.items():
        for event in events_of(runs):
            owners.setdefault((event.step, event.label), []).append(name)
    return [
        (step, label, colours[names[0]] if len(names) == 1 < len(groups) else "0.35")
        for (step, label), names in sorted(owners.items())
    ]


def draw_events(ax, marks: list[tuple[int, str, str]]) -> list:
    """A thin vertical line at each mark's step with its label at the bottom (the legends
    sit at the top left); returns the lines (so a test can read them back)."""
    lines, on_step = [], {}
    for step, label, colour in marks:
        lines.append(ax.axvline(step, color=colour, lw=0.8, ls="--", alpha=0.8, zorder=1))
        # labels of one step stacked up the line, not over each other
        above = on_step[step] = on_step.get(step, -1) + 1
        # x in data, y in axes fractions: the label stays in place whatever the y range
        ax.text(
            step,
            0.02 + 0.3 * above,
            f"{label} ",
            transform=ax.get_xaxis_transform(),
            rotation=90,
            va="bottom",
            ha="right",
            fontsize=7,
            color=colour,
        )
    return lines


def set_title(ax, title: str, groups, width: int = 72, fontsize: float = 10) -> None:
    """`title` with what its bands are for these compositions' seed counts (as the legend
    says: none for 1 seed, min to max for 2-3), each line wrapped at `width` characters: a
    title wider than its axes is clipped in the saved figure."""
    text = f"{title}; {bands_note(len(runs) for runs in groups.values())}"
    lines = [w for line in text.split("\n") for w in textwrap.wrap(line, width)]
    ax.set_title("\n".join(lines), fontsize=fontsize)


def save(fig, path: Path) -> None:
    """The figure as `path` (PNG) and beside it as SVG (same name, for papers and slides);
    the SVG carries no date and fixed element ids, so the same report gives the same bytes."""
    import matplotlib

    fig.savefig(path)
    with matplotlib.rc_context({"svg.hashsalt": "shepherd"}):
        fig.savefig(Path(path).with_suffix(".svg"), format="svg", metadata={"Date": None})


def _style(runs, colour) -> dict:
    """Reference compositions in greys, dashed; learners in their colour."""
    kind = runs[0].config.get("agent", {}).get("kind")
    if kind == "greedy":
        return dict(color="0.25", ls="--", lw=1.2)
    if kind in REFERENCE_KINDS:
        return dict(color="0.55", ls="-.", lw=1.2)
    return dict(color=colour, lw=1.6)


def plot(groups, points, rng, resamples, key: str, ylabel: str, path: Path, window: int):
    """WaterWorld's curve of Run attribute `key` ("cumulative" or "rate") per composition,
    with the events' markers; returns the marks drawn, (step, label, colour)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 4.8), dpi=110)
    colours = colours_of(groups)
    for name in _ordered(groups):
        runs = groups[name]
        reference = runs[0].config.get("agent", {}).get("kind") in REFERENCE_KINDS
        curves = np.array([getattr(r, key) for r in runs])
        x = points[: curves.shape[1]]
        mean, low, high = bootstrap_mean_ci(curves, rng, resamples)
        style = _style(runs, colours[name])
        ax.plot(
            x,
            mean,
            label=f"{name} ({seeds_label(len(runs))})" + (" [reference]" if reference else ""),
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
    marks = event_marks_of(groups, colours)
    draw_events(ax, marks)
    ax.set_xlabel("time step")
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left")
    title = (
        "Cumulative reward"
        if key == "cumulative"
        else f"Per-step reward (mean over the last {window:,} steps)"
    )
    set_title(ax, title, groups, width=80)
    fig.tight_layout()
    save(fig, path)
    plt.close(fig)
    return marks


def plot_series(groups, points, rng, resamples, series, ylabel: str, title: str, path: Path):
    """Curves of a goal task per composition, mean over seeds with 95% bootstrap bands.

    Args:
        groups: composition -> its runs.
        points: (P,) the steps the curves are sampled at.
        series: (get, label, line style) triples: get(run) -> (P,) curve; one line each per
            composition, in the composition's colour (e.g. success solid, touched dotted).

    Returns the events' marks drawn, (step, label, colour).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(10, 4.8), dpi=110)
    colours = colours_of(groups)
    for name in _ordered(groups):
        runs = groups[name]
        style = _style(runs, colours[name])
        reference = " [reference]" if "ls" in style else ""
        for get, label, ls in series:
            curves = np.array([get(r) for r in runs])
            x = points[: curves.shape[1]]
            mean, low, high = bootstrap_mean_ci(curves, rng, resamples)
            line = {**style, **({"ls": ls} if ls else {})}
            suffix = f", {label}" if label else ""
            ax.plot(x, mean, label=f"{name} ({seeds_label(len(runs))}){suffix}{reference}", **line)
            if len(runs) > 1:
                # a fainter band for a secondary (dotted) line keeps the main one readable
                alpha = 0.06 if ls else 0.15
                ax.fill_between(x, low, high, color=style["color"], alpha=alpha, lw=0)
    marks = event_marks_of(groups, colours)
    draw_events(ax, marks)
    ax.set_xlabel("time step")
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)
    # beside the axes: inside, it hid the curves near 1 (a solved task's touched rate)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0)
    set_title(ax, title, groups, width=64)
    fig.tight_layout()
    save(fig, path)
    plt.close(fig)
    return marks
