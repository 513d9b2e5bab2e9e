"""Run an experiment's plan into its results folder: one sweep per folder (an OS lock),
batches fanned out over worker processes or Ray, resumable, stopped cleanly by Ctrl-C."""

from __future__ import annotations

import gc
import os
import shutil
import signal
import socket
import sys
import threading
import time
import traceback
import uuid
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

from shepherd.agents.deep import DEEP_KINDS
from shepherd.harness.checks import check, check_places
from shepherd.harness.factory import composition_env, make_agent, make_env, world_of
from shepherd.harness.lock import folder_lock
from shepherd.harness.plan import Plan, experiment_identity, plan
from shepherd.harness.pool import GRACE_SECONDS, Interrupted, Pool
from shepherd.harness.progress import ProgressLines
from shepherd.harness.provenance import environment, invocation
from shepherd.harness.schema import ConfigError
from shepherd.harness.store import (
    TEMP_MARK,
    StoreError,
    events_table,
    read_experiment,
    run_dir,
    steps_table,
    verify_run,
    write_json,
    write_run,
    write_text,
)
from shepherd.harness.tracking import LiveBatch, tracker


@dataclass
class Outcome:
    """What a sweep did: runs finished now, skipped as done, and failures with messages."""

    finished: list[str] = field(default_factory=list)
    skipped: list[str] = field(default_factory=list)
    failed: dict[str, str] = field(default_factory=dict)
    interrupted: bool = False
    wall: float = 0.0


def execute_batch(task: tuple, progress=None) -> dict:
    """Run one batch (one composition, several seeds in lockstep) and write its runs.

    Args:
        task: (batch, out, versions): a batch of `Plan.batches`, the results folder and
            the versions to record.
        progress: optional callable(run_steps_done_since_last_call).

    Returns {"ok": True, "runs": [...]} or {"ok": False, "runs": [...], "error": text}; an
    error never escapes, so one failing batch does not stop the others.
    """
    from shepherd.harness.runner import run_batch, run_deep
    from shepherd.lifelong.events import run_events

    batch, out, versions = task[:3]
    spec, seeds = batch["spec"], batch["seeds"]
    names = [f"agent={spec['name']}/seed={s}" for s in seeds]
    start = time.time()
    # live tracking (task[3], the Tracker's spec): never fails the batch, see LiveBatch
    live = LiveBatch(task[3], batch) if len(task) > 3 and task[3] else None
    try:
        kernels = None  # which of shepherd.agents.fast.kernels ran (the same bytes either way)
        if spec["kind"] in DEEP_KINDS:  # sb3 owns its loop: the seeds train one by one
            trace = run_deep(
                spec, batch["env"], seeds, batch["steps"], progress=progress, watch=live
            )
        else:
            played = composition_env(spec, batch["env"])  # the recorded env stays the experiment's
            env = make_env(played, len(seeds))
            agent = make_agent(spec, world_of(played), seeds)
            kernels = getattr(agent, "kernels", None)
            report = None if progress is None else (lambda t: progress(len(seeds) * 1000))
            trace = run_batch(agent, env, seeds, batch["steps"], progress=report, watch=live)
            # An agent holds reference cycles (a Shepherd and its execution plan point at
            # each other), and a stepping loop allocates too few objects to trigger
            # Python's cyclic collector: a worker grew by one batch's tables per batch
            # (plain N60: 0.5 GB each) until the kernel killed it. Free them here, before
            # the runs are written, so a written run still means its batch is all but done.
            del agent, env
            gc.collect()
        if progress is not None:
            progress(len(seeds) * (batch["steps"] % 1000))
        wall = time.time() - start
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
                "worker": _worker(),
            }
            if trace.compute is not None:  # machine-dependent: never in the identity or hash
                meta["compute"] = trace.compute[i]
            events = run_events(meta["config"])
            write_run(
                Path(out), spec["name"], seed, table, meta, events_table(events) if events else None
            )
        error_log(out, spec["name"], seeds).unlink(missing_ok=True)  # an old failure's
        done = {"ok": True, "runs": names, "steps": len(seeds) * batch["steps"]}
        if live is not None:  # after the runs are stored: a tracked run is a stored one
            live.finish(trace)
            done.update(tracked=live.tracked, tracking_error=live.error)
        return done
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


def error_log(out, agent: str, seeds: list[int]) -> Path:
    """Where a failed batch's traceback is kept: <out>/errors/<agent>-seed<first>.log (a
    later success of the same batch removes it)."""
    return Path(out) / "errors" / f"{agent}-seed{seeds[0]}.log"


def _worker() -> dict:
    """Where a batch ran, for _run.json (metadata, not part of a run's identity or hash)."""
    ray = sys.modules.get("ray")  # imported in a Ray worker; never imported for this
    node = ray.get_runtime_context().get_node_id() if ray and ray.is_initialized() else None
    return {"host": socket.gethostname(), "pid": os.getpid(), "ray_node": node}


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


def run_sweep(cfg: dict, out: Path, echo=print) -> Outcome:
    """Run every unfinished run of the experiment into `out`; resumable, never mixing
    configs, and refused at once while another sweep or report holds `out`."""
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
            runner = _run_ray if cfg["backend"] == "ray" else _run_local
            try:
                runner(cfg, todo.batches, out, versions, outcome, track)
            except Interrupted:
                outcome.interrupted = True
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


@contextmanager
def _interruptible(on_second):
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


def _on_a_thread(task: tuple, progress) -> dict:
    """execute_batch(task, progress) on a thread while this one waits, so that a Ctrl-C is
    acted on at once: Python runs signal handlers on the main thread only, between
    bytecodes, and a numba compile (tens of seconds for a stack of many tilings, compiled
    anew for each count) keeps it in C until it returns. On Interrupted the batch stops at
    its next progress call, before it writes a run; one already writing gets GRACE_SECONDS
    to finish, and one still compiling is left to die with the process."""
    stop, result = threading.Event(), {}

    def report(steps: int) -> None:
        if stop.is_set():
            raise Interrupted("stopped")
        progress(steps)

    def work() -> None:
        try:
            result["value"] = execute_batch(task, report)
        except Interrupted:
            pass
        except BaseException as err:  # execute_batch keeps Exceptions; SystemExit, say
            runs = _names(task[0])
            result["value"] = {"ok": False, "runs": runs, "error": f"{type(err).__name__}: {err}"}

    thread = threading.Thread(target=work, name="shepherd-batch", daemon=True)
    thread.start()
    try:
        while thread.is_alive():
            thread.join(0.25)
    except Interrupted:
        stop.set()
        thread.join(GRACE_SECONDS)
        raise
    return result["value"]


def _record(result: dict, outcome: Outcome, echo=print, bar=None, batch=None, track=None) -> None:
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


def _progress_bar(batches: list[dict], every: float = 0):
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


def _echo(bar):
    def echo(text, file=sys.stdout):
        bar.write(text, file=file)

    return echo


def _run_local(cfg, batches, out, versions, outcome, track=None) -> None:
    workers = min(cfg["workers"] or os.cpu_count() or 1, len(batches))
    bar = _progress_bar(batches, cfg.get("progress_every", 0))
    live = track.spec() if track is not None else None
    tasks = [(b, str(out), versions, live) for b in batches]

    def record(index, result):
        _record(result, outcome, _echo(bar), bar, batches[index], track)
        if track is not None and track.broken:  # the batches not sent yet go untracked
            tasks[:] = [task[:3] + (None,) for task in tasks]

    try:
        if workers == 1:  # in-process: no pool start-up for a single stream of batches
            with _interruptible(lambda: None):
                for index, task in enumerate(tasks):
                    record(index, _on_a_thread(task, bar.update))
            return
        pool = Pool(execute_batch, workers)

        def died(index, why):
            _record(
                {
                    "ok": False,
                    "runs": [
                        f"agent={batches[index]['spec']['name']}/seed={s}"
                        for s in batches[index]["seeds"]
                    ],
                    "error": why,
                },
                outcome,
                _echo(bar),
                bar,
            )

        with _interruptible(pool.kill):
            pool.run(tasks, record, bar.update, died)
    finally:
        bar.close()


# A batch lost with its worker or node is sent again up to RAY_RETRIES times, then its
# runs are reported as failed. The driver resends it, not Ray (max_retries=0): Ray's own
# retries are silent, and a resend is said on the console with the runs it holds. A resend
# is safe: runs are written by rename, a run without _run.json is unfinished, and a rerun
# writes the same bytes.
RAY_RETRIES = 2
SHARED_MARK = f".ray-sweep{TEMP_MARK}"  # a temp name: clean_temp removes one a kill left


def _names(batch: dict) -> list[str]:
    return [f"agent={batch['spec']['name']}/seed={s}" for s in batch["seeds"]]


def _ray_batch(task: tuple, mark: str) -> dict:
    """execute_batch on a Ray worker, once it sees the driver's results folder: a node
    without it would write its runs into a folder of its own, lost to the sweep."""
    batch, out = task[:2]
    if not (Path(out) / mark).is_file():
        return {
            "ok": False,
            "runs": _names(batch),
            "error": f"out={out} is not this sweep's results folder on node "
            f"{socket.gethostname()}: with backend=ray, out must be an absolute path on a "
            "file system every node shares, mounted at the same path",
        }
    return execute_batch(task)


def _lost_errors(ray) -> tuple:
    """The errors of a batch whose worker or node died, which a resend may cure (an OOM
    kill too: another node may have the memory; RAY_RETRIES bounds it)."""
    e = ray.exceptions
    return (
        e.WorkerCrashedError,
        e.NodeDiedError,
        e.LocalRayletDiedError,
        e.ObjectLostError,
        e.OutOfMemoryError,
    )


def _join_ray(ray, address) -> None:
    if ray.is_initialized():  # a caller's own ray.init (the tests, a notebook)
        return
    try:
        ray.init(
            address=address,
            include_dashboard=False,
            log_to_driver=False,
            ignore_reinit_error=True,
        )
    except ConnectionError as err:
        raise ConfigError(f"ray.address={address}: no Ray cluster to join ({err})") from None


def _run_ray(cfg, batches, out, versions, outcome, track=None) -> None:
    """The sweep's batches on Ray (a local instance, or the cluster `ray.address` names),
    recorded into `outcome` as they end; the results folder must be shared by every node."""
    try:
        import ray
    except ImportError:
        raise ConfigError(
            "backend=ray needs Ray: python -m pip install 'shepherd-rl[ray]'"
        ) from None
    _join_ray(ray, cfg["ray"]["address"])
    out = Path(out).resolve()  # the workers write here: the same path on every node
    mark = out / f"{SHARED_MARK}{uuid.uuid4().hex}"
    mark.write_text("the Ray workers of a running sweep look for this file\n")
    bar = _progress_bar(batches, cfg.get("progress_every", 0))
    live = track.spec() if track is not None else None
    results = _ray_results(ray, batches, (str(out), versions, mark.name, live), _echo(bar))
    try:
        with _interruptible(lambda: None):
            for batch, result in results:
                bar.update(len(batch["seeds"]) * batch["steps"])
                _record(result, outcome, _echo(bar), bar, batch, track)
    except KeyboardInterrupt as err:  # ray.wait turns the handler's Interrupted into a plain one
        raise err if isinstance(err, Interrupted) else Interrupted("SIGINT") from None
    finally:
        results.close()  # cancels what still runs (Ctrl-C)
        bar.close()
        mark.unlink(missing_ok=True)


def _ray_results(ray, batches, where, echo):
    """(batch, result) of each batch as it ends; a batch lost with its worker or node is
    sent again (RAY_RETRIES), in one line on the console. Closing it cancels the rest."""
    remote = ray.remote(_ray_batch).options(max_retries=0)  # resent here: see RAY_RETRIES
    out, versions, mark, live = (*where, None)[:4]  # live: the Tracker's spec, or None
    refs, sent = {}, [0] * len(batches)

    def send(index: int) -> None:
        refs[remote.remote((batches[index], out, versions, live), mark)] = index
        sent[index] += 1

    for index in range(len(batches)):
        send(index)
    try:
        while refs:
            # a timeout, so that a Ctrl-C is seen within a second whatever Ray does
            ready, _ = ray.wait(list(refs), num_returns=1, timeout=1.0)
            for ref in ready:
                index = refs.pop(ref)
                result = _ray_result(ray, ref, batches[index], sent[index], echo)
                if result is None:
                    send(index)
                else:
                    yield batches[index], result
    finally:
        for ref in refs:
            ray.cancel(ref, force=True)


def _ray_result(ray, ref, batch: dict, sent: int, echo) -> dict | None:
    """What a finished Ray task gave, as execute_batch's result; None: send it again."""
    try:
        return ray.get(ref)
    except _lost_errors(ray) as err:
        why = f"its worker or node was lost ({type(err).__name__})"
        if sent <= RAY_RETRIES:
            names = ", ".join(_names(batch))
            echo(f"{why}: sending {names} again ({sent} of {RAY_RETRIES})", file=sys.stderr)
            return None
        return {"ok": False, "runs": _names(batch), "error": f"{why}, sent {sent} times"}
    except ray.exceptions.RayError as err:  # e.g. a node where shepherd does not import
        error = f"{type(err).__name__}: {str(err).strip().splitlines()[-1]}"
        return {"ok": False, "runs": _names(batch), "error": error}
