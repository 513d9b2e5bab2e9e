"""What a sweep's driver keeps while its batches run, on either backend: the Outcome, one
progress bar, and Ctrl-C handling (once: stop cleanly; twice: at once)."""

from __future__ import annotations

import os
import signal
import sys
import threading
from contextlib import contextmanager
from dataclasses import dataclass, field

from shepherd.harness.pool import Interrupted
from shepherd.harness.progress import ProgressLines


@dataclass
class Outcome:
    """What a sweep did: runs finished now, skipped as done, and failures with messages;
    `pruned`: why a search's pruner stopped it (trial_watch.py), else None."""

    finished: list[str] = field(default_factory=list)
    skipped: list[str] = field(default_factory=list)
    failed: dict[str, str] = field(default_factory=dict)
    interrupted: bool = False
    wall: float = 0.0
    pruned: str | None = None


@contextmanager
def interruptible(on_second):
    """Ctrl-C or SIGTERM raises Interrupted once; a second one calls on_second() and
    exits the process at once (exit 130)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def second(signum, frame):
        on_second()
        os.write(2, b"\ninterrupted again: stopped at once\n")
        os._exit(130)

    def first(signum, frame):
        signal.signal(signal.SIGINT, second)
        signal.signal(signal.SIGTERM, second)
        raise Interrupted(signal.Signals(signum).name)

    old = {s: signal.signal(s, first) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for s, handler in old.items():
            signal.signal(s, handler)


def record_result(
    result: dict, outcome: Outcome, echo=print, bar=None, batch=None, track=None
) -> None:
    """Record a batch's result into `outcome`; a pruned one raises Interrupted, which stops
    the sweep's other batches as a Ctrl-C does (the trial's value is known)."""
    if result.get("pruned"):
        outcome.pruned = result["pruned"]
        echo(f"{', '.join(result['runs'])}: {result['pruned']}; the trial's other runs are not run")
        raise Interrupted("pruned")
    if not result["ok"]:
        for name in result["runs"]:
            outcome.failed[name] = result["error"]
        echo(f"error in {', '.join(result['runs'])}: {result['error']}", file=sys.stderr)
    else:
        outcome.finished.extend(result["runs"])
        if track is not None and batch is not None:  # its runs are on disk now
            track.echo = echo
            track.record(batch, result)
    if bar is not None:
        bar.set_postfix_str(
            f"runs done {len(outcome.finished)}/{bar.runs}"
            + (f", failed {len(outcome.failed)}" if outcome.failed else "")
        )


def progress_bar(batches: list[dict], every: float = 0):
    """One bar in the parent: run-steps done, steps/s and ETA, runs done. Off a terminal,
    where tqdm shows nothing, a line every `every` seconds instead (0: none)."""
    from tqdm import tqdm

    total = sum(len(b["seeds"]) * b["steps"] for b in batches)
    runs = sum(len(b["seeds"]) for b in batches)
    if every and not sys.stderr.isatty():
        return ProgressLines(total, runs, every)
    bar = tqdm(
        total=total,
        unit="step",
        unit_scale=True,
        dynamic_ncols=True,
        desc="run-steps",
        disable=None,
        file=sys.stderr,
    )
    bar.runs = runs
    return bar


def echo_to(bar):
    def echo(text, file=sys.stdout):
        bar.write(text, file=file)

    return echo
