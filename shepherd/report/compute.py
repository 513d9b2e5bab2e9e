"""The agent's compute on the report's axis: each run's recorded CPU seconds (_run.json's
`compute`, written by shepherd.agents.compute.ComputeMeter) cumulated over its steps, the
core-seconds per 1,000 steps of the summary table and the core-seconds to reach a bar.

A record holds the agent's and the env's process CPU seconds per window of `window` steps
(the last window may be short); the cumulative seconds after step t are linear within a
window. Process CPU time counts every core a process keeps busy, hence core-seconds. A
composition is on the compute axis only if every one of its runs has a record, so its
bands are over the seeds of its steps plot; runs written before compute was recorded have
none, and such compositions are named as left out.
"""

from __future__ import annotations

import html
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from shepherd.report.goals import mean_ci
from shepherd.report.tables import components_of, frame_markdown

#: the summary table's compute columns (added only when some composition has a record)
SUMMARY_COLUMNS = ("agent_core_s_per_1000", "env_core_s_per_1000")
SUMMARY_NOTE = (
    "Agent (env) core-seconds per 1,000 steps: the process CPU seconds of the agent's act "
    "and learn, sb3's training included (of the env's step), per 1,000 steps over the whole "
    "run, mean over seeds; seeds stepped together in one batch are metered once and each "
    "given its share. The first 1,000 steps also hold one-off costs, such as numba "
    "compiling a Shepherd's kernels. Core-seconds vary by machine (see Provenance)."
)
VARIES = (
    "Core-seconds are process CPU time on the machine that ran the runs: they vary by "
    "machine (CPU model, cores, torch threads), so compare them within one machine."
)


@dataclass
class RunCompute:
    """One run's compute cumulated at its windows' ends (W windows)."""

    ends: np.ndarray  # (W + 1,) step counts 0, window, 2 window, ..., the run's steps
    agent: np.ndarray  # (W + 1,) the agent's cumulative core-seconds after `ends` steps
    env: np.ndarray  # (W + 1,) the env's
    machine: dict

    def agent_at(self, steps) -> np.ndarray:
        """(...,) 1-based step counts (NaN: never) -> the agent's cumulative core-seconds
        after them, linear within a window (NaN stays NaN)."""
        steps = np.asarray(steps, np.float64)
        return np.where(np.isfinite(steps), np.interp(steps, self.ends, self.agent), np.nan)

    def per_1000(self, which: str = "agent") -> float:
        """Core-seconds per 1,000 steps over the whole run."""
        return 1000.0 * float(getattr(self, which)[-1]) / float(self.ends[-1])


def of_run(meta: dict, steps: int) -> tuple[RunCompute | None, str]:
    """A run's compute from its _run.json `meta` and its length, or None and why not (no
    record: written before compute was recorded; or a record that does not fit the run)."""
    record = meta.get("compute")
    if record is None:
        return None, "no compute record"
    try:
        window = int(record["window"])
        agent = np.asarray(record["agent_cpu_seconds"], np.float64)
        env = np.asarray(record["env_cpu_seconds"], np.float64)
    except (KeyError, TypeError, ValueError):
        return None, "a damaged compute record"
    count = -(-steps // window) if window > 0 else -1
    if agent.shape != (count,) or env.shape != (count,) or steps < 1:
        return None, f"a compute record that does not fit its {steps:,} steps"
    if not (np.isfinite(agent).all() and np.isfinite(env).all()) or (agent < 0).any():
        return None, "a damaged compute record"
    ends = np.minimum(np.arange(count + 1) * window, steps).astype(np.float64)
    zero = np.zeros(1)
    machine = record.get("machine") if isinstance(record.get("machine"), dict) else {}
    return RunCompute(
        ends,
        np.concatenate([zero, np.cumsum(agent)]),
        np.concatenate([zero, np.cumsum(env)]),
        machine,
    ), ""


@dataclass
class Usable:
    """The compositions on the compute axis and those left out of it."""

    runs: dict[str, list[RunCompute]] = field(default_factory=dict)  # in the groups' order
    left_out: dict[str, str] = field(default_factory=dict)  # composition -> why


def usable(groups: dict) -> Usable:
    """Per composition (groups: name -> its report Runs) its runs' compute, if every run
    has a record; else the composition is left out, with how many runs lack one."""
    found = Usable()
    for name, runs in groups.items():
        pairs = [of_run(r.meta, r.steps) for r in runs]
        lacking = [why for c, why in pairs if c is None]
        if not lacking:
            found.runs[name] = [c for c, _ in pairs]
            continue
        reasons = sorted(set(lacking))
        found.left_out[name] = f"{len(lacking)} of {len(runs)} runs with " + " or ".join(reasons)
    return found


def left_out_note(found: Usable, what: str) -> str:
    """One sentence naming the compositions left out of `what` (empty if none is)."""
    if not found.left_out:
        return ""
    names = "; ".join(f"{name} ({why})" for name, why in found.left_out.items())
    return f"Left out of {what}: {names}."


def figure_note(groups: dict, found: Usable, goal_task: bool, events: bool) -> str:
    """The figures' note on their twins against compute, leading space included (empty
    when no run recorded compute)."""
    if not found.runs:
        if not any("compute" in r.meta for runs in groups.values() for r in runs):
            return ""  # written before compute was recorded: the report as it was
        lacking = "; ".join(f"{name}: {why}" for name, why in found.left_out.items())
        return (
            " No figures against compute: no composition has a compute record for every "
            f"run ({lacking})."
        )
    summed = not goal_task and any(components_of(name, groups) for name in groups)
    only = [
        what
        for what, drawn in (("event markers", events), ("the sums of components", summed))
        if drawn
    ]
    note = (
        " Each figure against steps is followed by the same against the agent's cumulative "
        "core-seconds (`_vs_compute`, log scale), each seed read at the core-seconds it had "
        "spent, over the range every seed of the composition reaches"
        + (f"; {' and '.join(only)} are drawn against steps only" if only else "")
        + f". Compute measured on {machines_line(found)}; it varies by machine (see "
        "Provenance)."
    )
    left = left_out_note(found, "the figures against compute")
    return note + (f" {left}" if left else "")


def summary_notes(found: Usable) -> list[str]:
    """The summary table's note on its compute columns (none without them)."""
    if not found.runs:
        return []
    left = left_out_note(found, "these columns (NaN)")
    return [SUMMARY_NOTE + (f" {left}" if left else "")]


def machine_text(machine: dict) -> str:
    cpu = machine.get("cpu") or "an unnamed CPU"
    text = f"{cpu}, {machine.get('logical_cores', '?')} logical cores"
    threads = machine.get("torch_threads")
    return text + (f", {threads} torch thread{'s' * (threads != 1)}" if threads else "")


def machines(found: Usable) -> list[tuple[str, list[str]]]:
    """The machines that measured the compute, each with the compositions it measured."""
    seen: dict[str, list[str]] = {}
    for name, computes in found.runs.items():
        for text in dict.fromkeys(machine_text(c.machine) for c in computes):
            seen.setdefault(text, []).append(name)
    return list(seen.items())


def machines_line(found: Usable) -> str:
    """Which machine(s) measured the compute (with their compositions if several)."""
    listed = machines(found)
    if len(listed) == 1:
        return listed[0][0]
    return "; ".join(f"{text} ({', '.join(names)})" for text, names in listed)


def add_summary_columns(table: pd.DataFrame, found: Usable) -> pd.DataFrame:
    """The summary table with the agent's and the env's mean core-seconds per 1,000 steps
    appended (NaN for a composition left out); the table as it is if none has a record."""
    if not found.runs:
        return table
    table = table.copy()
    for column, which in zip(SUMMARY_COLUMNS, ("agent", "env")):
        table[column] = [
            float(np.mean([c.per_1000(which) for c in found.runs[name]]))
            if name in found.runs
            else np.nan
            for name in table["composition"]
        ]
    return table


def short(value) -> str:
    """A core-seconds figure for a table shown: three significant digits (a tabular agent's
    are ~1/1,000 of a deep agent's, so two decimals would show 0.0)."""
    if not np.isfinite(value):
        return "nan"
    return f"{value:,.0f}" if abs(value) >= 100 else f"{value:.3g}"


def shown(frame: pd.DataFrame, columns) -> pd.DataFrame:
    """`frame` with its core-seconds `columns` as `short` text."""
    frame = frame.copy()
    for column in columns:
        if column in frame:
            frame[column] = [short(v) for v in frame[column]]
    return frame


#: the core-seconds columns of a core-seconds-to-reach table
REACH_COLUMNS = (
    "core_s_mean",
    "ci_low",
    "ci_high",
    "core_s_median",
    "core_s_min",
    "core_s_max",
    "budget_core_s",
)


def reach_table(
    steps_of: dict[str, np.ndarray],
    found: Usable,
    rng: np.random.Generator,
    resamples: int,
    goal: bool,
) -> pd.DataFrame:
    """Per composition on the compute axis: each seed's agent core-seconds at the step it
    first reaches the bar (steps_of: name -> (S,) 1-based steps, NaN: never, in its runs'
    order), mean over the seeds that reach it (95% bootstrap CI), fastest and slowest, and
    the mean core-seconds of a whole run (`budget_core_s`). A goal task's table (`goal`)
    also has `never` and the median, as its steps tables do."""
    rows = []
    for name, steps in steps_of.items():
        if name not in found.runs:
            continue
        computes = found.runs[name]
        seconds = np.array([c.agent_at(s) for c, s in zip(computes, steps)])
        hit = seconds[np.isfinite(seconds)]
        mean, low, high = mean_ci(hit, rng, resamples)
        row = {"composition": name, "seeds": len(seconds), "reached": len(hit)}
        if goal:
            row["never"] = len(seconds) - len(hit)
        row |= {"core_s_mean": mean, "ci_low": low, "ci_high": high}
        if goal:
            row["core_s_median"] = float(np.median(hit)) if len(hit) else np.nan
        row |= {
            "core_s_min": hit.min() if len(hit) else np.nan,
            "core_s_max": hit.max() if len(hit) else np.nan,
            "budget_core_s": float(np.mean([c.agent[-1] for c in computes])),
        }
        rows.append(row)
    return pd.DataFrame(rows)


def reach_caption(found: Usable) -> str:
    text = (
        "Core-seconds to reach: each seed's cumulative agent core-seconds (process CPU time, "
        "linear within a 1,000-step window) at the step the table above finds; mean over the "
        "seeds that reach the bar (95% bootstrap CI), `budget_core_s` a whole run's mean. "
        "Core-seconds vary by machine (see Provenance)."
    )
    note = left_out_note(found, "this table")
    return text + (f" {note}" if note else "")


def reach_section(
    head: str,
    steps_of: dict[str, np.ndarray],
    found: Usable,
    rng: np.random.Generator,
    resamples: int,
    goal: bool,
    path,
) -> tuple[list[str], str]:
    """The core-seconds table beside a steps-to-reach table titled `head` ("Steps to
    reach ..."), written to `path` as CSV; empty if no composition has a compute record."""
    if not found.runs:
        return [], ""
    frame = reach_table(steps_of, found, rng, resamples, goal)
    frame.to_csv(path, index=False)
    title = "Core-seconds" + head[len("Steps") :]
    text, table = reach_caption(found), shown(frame, REACH_COLUMNS)
    lines = [f"## {title}", "", frame_markdown(table), "", text, ""]
    page = (
        f"<h2>{html.escape(title, quote=False)}</h2>{table.round(2).to_html(index=False)}"
        f"<p>{html.escape(text)}</p>"
    )
    return lines, page
