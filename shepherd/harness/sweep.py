"""Run an experiment's plan into its results folder: one sweep per folder (an OS lock),
batches fanned out over worker processes (sweep_local.py) or Ray (sweep_ray.py),
resumable, stopped cleanly by Ctrl-C (sweep_driver.py); a batch itself: batch.py."""

from __future__ import annotations

import os
import shutil
import sys
import time
from contextlib import contextmanager
from functools import partial
from pathlib import Path

from shepherd.harness.batch import error_log, execute_batch
from shepherd.harness.checks import check, check_places
from shepherd.harness.lock import folder_lock
from shepherd.harness.plan import Plan, experiment_identity, plan
from shepherd.harness.pool import Interrupted
from shepherd.harness.provenance import environment, invocation
from shepherd.harness.schema import ConfigError
from shepherd.harness.store import (
    TEMP_MARK,
    StoreError,
    read_experiment,
    run_dir,
    verify_run,
    write_json,
)
from shepherd.harness.sweep_driver import Outcome
from shepherd.harness.sweep_local import run_local
from shepherd.harness.sweep_ray import RAY_RETRIES, SHARED_MARK, _ray_batch, _ray_results, run_ray
from shepherd.harness.tracking import tracker

__all__ = [  # what callers and tests import from here
    "RAY_RETRIES",
    "SHARED_MARK",
    "Outcome",
    "_ray_batch",
    "_ray_results",
    "clean_temp",
    "error_log",
    "execute_batch",
    "run_sweep",
    "sweep_lock",
    "written",
]


@contextmanager
def sweep_lock(cfg: dict, out: Path):
    """Hold `out`'s lock for a sweep (and what the caller does after it, e.g. its report).
    A config refused by planning leaves no folder behind: a new folder is planned first."""
    out = Path(out)
    check(cfg)  # Python callers too: names and values are checked before anything is written
    check_places(cfg, out)
    if not out.exists():
        plan(cfg, out)
    try:
        with folder_lock(out, "shepherd-run"):
            yield
    except StoreError as err:
        if "not a writable folder" in str(err):
            raise ConfigError(f"out={err}") from None
        raise


def run_sweep(cfg: dict, out: Path, echo=print, trial: dict | None = None) -> Outcome:
    """Run every unfinished run of the experiment into `out`; resumable, never mixing
    configs, and refused at once while another sweep or report holds `out`. `trial`: a
    search trial's spec (trial_watch.py), which its first seed's run reports to and which
    its pruner may stop (`Outcome.pruned`)."""
    out = Path(out)
    with sweep_lock(cfg, out):
        removed = clean_temp(out)
        todo = plan(cfg, out)
        _apply(todo, out)
        record = {"identity": experiment_identity(cfg), "seeds": cfg["seeds"], "config": cfg}
        # the invocation that ran runs: a rerun with nothing to do keeps the previous one
        previous = _previous_invocation(out)
        record["invocation"] = invocation() if todo.batches or not previous else previous
        write_json(out / "experiment.json", record)
        for path, why in todo.redo:
            echo(f"redoing {path}: {why}", file=sys.stderr)
        if removed:
            echo(f"removed {removed} temp file(s) left by a killed writer", file=sys.stderr)
        outcome = Outcome(skipped=todo.done)
        echo(
            f"{len(todo.done)} run(s) already done, {len(todo.runs)} to run in "
            f"{len(todo.batches)} batch(es) -> {out}"
        )
        start = time.time()
        versions = environment()
        track = tracker(cfg, out, echo, versions)
        if track is not None and todo.done:  # e.g. tracking= added to a finished folder
            _catch_up(track, todo.done, echo)
        if todo.batches:
            # execute_batch as this module holds it now (a test may stand in its own)
            runner = (
                run_ray if cfg["backend"] == "ray" else partial(run_local, execute=execute_batch)
            )
            try:
                runner(cfg, todo.batches, out, versions, outcome, track, trial)
            except Interrupted:
                outcome.interrupted = outcome.pruned is None
            clean_temp(out)  # what terminated or killed workers were writing
        outcome.finished = written(todo, out)  # what is on disk, even after an interrupt
        outcome.wall = time.time() - start
        if todo.batches:
            record["invocation"]["wall_seconds"] = round(outcome.wall, 3)
            write_json(out / "experiment.json", record)
        return outcome


def _catch_up(track, done: list[str], echo) -> None:
    """Log the finished runs `done` (agent=<n>/seed=<s>) that are not tracked yet."""
    runs = []
    for name in done:
        agent, seed = name.split("/seed=")
        runs.append((agent.removeprefix("agent="), int(seed)))
    logged = track.catch_up(runs)
    if logged:
        echo(
            f"tracking: logged {logged} finished run(s) that were not tracked yet to "
            f"{track.sink.where}",
            file=sys.stderr,
        )


def _previous_invocation(out: Path) -> dict | None:
    """The invocation experiment.json holds; None if none or damaged (overwrite=true)."""
    try:
        return (read_experiment(out) or {}).get("invocation")
    except StoreError:
        return None


def written(todo: Plan, out: Path) -> list[str]:
    """The planned runs that are now finished with their planned hash."""
    names = []
    for agent, seed, digest in todo.runs:
        try:
            meta = verify_run(run_dir(out, agent, seed), agent, seed)
        except StoreError:
            continue
        if meta.get("hash") == digest:
            names.append(f"agent={agent}/seed={seed}")
    return names


def clean_temp(out: Path) -> int:
    """Remove temp files and folders a killed writer left (the lock says none is live)."""
    count = 0
    for path in list(Path(out).glob(f"**/.*{TEMP_MARK}*")) + list(Path(out).glob(".trash-*")):
        if path.is_dir():
            shutil.rmtree(path, ignore_errors=True)
        else:
            path.unlink(missing_ok=True)
        count += 1
    return count


def _apply(todo: Plan, out: Path) -> None:
    """Remove what the plan replaces: moved aside first, so a kill never leaves a
    half-deleted run folder that could read as finished."""
    doomed = [out / "runs"] if todo.wipe and (out / "runs").exists() else todo.remove
    if not doomed:
        return
    trash = out / f".trash-{os.getpid()}"
    trash.mkdir(exist_ok=True)
    for i, path in enumerate(doomed):
        os.replace(path, trash / str(i))
    shutil.rmtree(trash)
