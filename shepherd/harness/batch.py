"""One batch (a composition, several seeds in lockstep) played and its runs written: what a
sweep's worker process, thread or Ray task runs."""

from __future__ import annotations

import gc
import os
import socket
import sys
import time
import traceback
from pathlib import Path

from shepherd.harness.factory import composition_env, make_agent, make_env, world_of
from shepherd.harness.kinds import KINDS
from shepherd.harness.store_layout import write_text
from shepherd.harness.store_write import events_table, steps_table, write_run
from shepherd.harness.tracking_live import LiveBatch
from shepherd.harness.trial_watch import Pruned, TrialWatch, watches


def execute_batch(task: tuple, progress=None) -> dict:
    """Run one batch (one composition, several seeds in lockstep) and write its runs.

    Args:
        task: (batch, out, versions[, tracking[, trial]]): a batch of `Plan.batches`, the
            results folder, the versions to record, the Tracker's spec and a search
            trial's (trial_watch.py), each None for none.
        progress: optional callable(run_steps_done_since_last_call).

    Returns {"ok": True, "runs": [...]} or {"ok": False, "runs": [...], "error": text}
    (with "pruned": text when the search's pruner stopped it: nothing is written); an
    error never escapes, so one failing batch does not stop the others.
    """
    batch, out, versions = task[:3]
    spec, seeds = batch["spec"], batch["seeds"]
    names = batch_names(batch)
    start = time.time()
    # live tracking (task[3], the Tracker's spec): never fails the batch, see LiveBatch
    live = LiveBatch(task[3], batch) if len(task) > 3 and task[3] else None
    trial = TrialWatch(task[4], batch) if len(task) > 4 and task[4] else None
    try:
        trace, kernels = play(batch, progress, watches(live, trial))
        write_runs(batch, out, versions, trace, kernels, time.time() - start)
        error_log(out, spec["name"], seeds).unlink(missing_ok=True)  # an old failure's
        done = {"ok": True, "runs": names, "steps": len(seeds) * batch["steps"]}
        if live is not None:  # after the runs are stored: a tracked run is a stored one
            live.finish(trace)
            done.update(tracked=live.tracked, tracking_error=live.error)
        return done
    except Pruned as pruned:  # not an error: the search stops the trial's runs
        if live is not None:
            live.abort()
        return {"ok": False, "runs": names, "error": str(pruned), "pruned": str(pruned)}
    except Exception as err:  # reported with its runs; the sweep goes on
        if live is not None:
            live.abort()
        error = f"{type(err).__name__}: {err}"
        text = traceback.format_exc()
        log = error_log(out, spec["name"], seeds)
        try:  # the whole story in the folder, one line on the console
            write_text(log, f"{', '.join(names)}\n\n{text}")
            error += f" (traceback in {log})"
        except OSError:
            pass
        return {"ok": False, "runs": names, "error": error, "traceback": text}


def play(batch: dict, progress=None, watch=None) -> tuple:
    """The batch's seeds played: (its trace, each column (T, seeds), and the name of the
    kernels that ran, None for a deep kind; the same bytes either way); `watch` as
    run_batch's (live tracking, a search trial's reports)."""
    from shepherd.harness.runner import run_batch, run_deep

    spec, seeds = batch["spec"], batch["seeds"]
    kernels = None
    if KINDS[spec["kind"]].build is None:  # deep: sb3 owns its loop, seeds train one by one
        trace = run_deep(spec, batch["env"], seeds, batch["steps"], progress=progress, watch=watch)
    else:
        played = composition_env(spec, batch["env"])  # the recorded env stays the experiment's
        env = make_env(played, len(seeds))
        agent = make_agent(spec, world_of(played), seeds)
        kernels = getattr(agent, "kernels", None)
        report = None if progress is None else (lambda t: progress(len(seeds) * 1000))
        trace = run_batch(agent, env, seeds, batch["steps"], progress=report, watch=watch)
        # An agent holds reference cycles (a Shepherd and its execution plan point at
        # each other), and a stepping loop allocates too few objects to trigger
        # Python's cyclic collector: a worker grew by one batch's tables per batch
        # (plain N60: 0.5 GB each) until the kernel killed it. Free them here, before
        # the runs are written, so a written run still means its batch is all but done.
        del agent, env
        gc.collect()
    if progress is not None:
        progress(len(seeds) * (batch["steps"] % 1000))
    return trace, kernels


def write_runs(batch: dict, out, versions: dict, trace, kernels, wall: float) -> None:
    """Each seed's run of the played batch into `out`: steps, _run.json, events."""
    from shepherd.harness.events import run_events

    spec, seeds = batch["spec"], batch["seeds"]
    for i, (seed, digest) in enumerate(zip(seeds, batch["hashes"])):
        success = None if trace.success is None else trace.success[:, i]
        table = steps_table(
            trace.reward[:, i], trace.green[:, i], trace.red[:, i], trace.reset[:, i], success
        )
        meta = {
            "hash": digest,
            "experiment": batch.get("experiment"),  # the report leaves a copied run out
            "config": {"env": batch["env"], "agent": spec, "steps": batch["steps"]},
            "versions": versions,
            "kernels": kernels,
            "wall_seconds": round(wall, 3),
            "batch_seeds": seeds,
            "worker": worker_place(),
        }
        if trace.compute is not None:  # machine-dependent: never in the identity or hash
            meta["compute"] = trace.compute[i]
        events = run_events(meta["config"])
        write_run(
            Path(out), spec["name"], seed, table, meta, events_table(events) if events else None
        )


def error_log(out, agent: str, seeds: list[int]) -> Path:
    """Where a failed batch's traceback is kept: <out>/errors/<agent>-seed<first>.log (a
    later success of the same batch removes it)."""
    return Path(out) / "errors" / f"{agent}-seed{seeds[0]}.log"


def worker_place() -> dict:
    """Where a batch ran, for _run.json (metadata, not part of a run's identity or hash)."""
    ray = sys.modules.get("ray")  # imported in a Ray worker; never imported for this
    node = ray.get_runtime_context().get_node_id() if ray and ray.is_initialized() else None
    return {"host": socket.gethostname(), "pid": os.getpid(), "ray_node": node}


def batch_names(batch: dict) -> list[str]:
    return [f"agent={batch['spec']['name']}/seed={s}" for s in batch["seeds"]]
