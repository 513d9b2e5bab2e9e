"""Expand an experiment into runs, skip what is done, fan batches out over processes or Ray."""

from __future__ import annotations

import math
import os
import platform
import shutil
import subprocess
import sys
import time
import traceback
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass, field
from multiprocessing import get_context
from pathlib import Path

from shepherd import __version__
from shepherd.config import (DEEP_KINDS, ConfigError, compositions, fingerprint,
                             game_identity, make_agent, make_env)
from shepherd.store import read_json, run_status, steps_table, write_json, write_run

Q_BYTES_PER_BATCH = 4 * 2**30  # cap a batch's Q-values at this many bytes


@dataclass
class Outcome:
    """What a sweep did: runs finished now, skipped as done, and failures with messages."""

    finished: list[str] = field(default_factory=list)
    skipped: list[str] = field(default_factory=list)
    failed: dict[str, str] = field(default_factory=dict)
    interrupted: bool = False
    wall: float = 0.0


def run_hash(env: dict, spec: dict, steps: int, seed: int) -> str:
    """The identity of one run: what it computes, nothing about where or how.

    A run whose first deal is dead (no green) is marked: its bytes changed when continuous
    play began re-dealing that deal on the first step, as PLE does; the adapter always
    did, so env=ple runs keep their hash, as do all runs of other seeds."""
    from shepherd.env import Rules, first_deal_is_dead

    identity = {"env": game_identity(env), "agent": spec, "steps": steps, "seed": seed}
    rules = Rules(**{k: v for k, v in env.items() if k != "name"})
    if env.get("name") != "ple" and first_deal_is_dead(rules, seed):
        identity["redeal_first"] = True
    return fingerprint(identity)


def experiment_identity(cfg: dict) -> dict:
    """What makes two sweeps the same experiment. Seeds and compositions may differ: more
    of either extends the experiment, and each run's own hash (`run_hash`) refuses a run
    folder that holds another config of the same composition name and seed."""
    return {"experiment": cfg["experiment"]["name"], "env": game_identity(cfg["env"]),
            "steps": cfg["steps"]}


def _same_experiment(previous: dict, identity: dict) -> bool:
    """Whether experiment.json's identity is this one (written before compositions left
    the identity, it lists them: they are compared run by run instead)."""
    stored = dict(previous.get("identity") or {})
    stored.pop("compositions", None)
    return fingerprint(stored) == fingerprint(identity)


def plan(cfg: dict, out: Path) -> tuple[list[dict], list[str]]:
    """The runs still to do, as batches, and the names of the runs already done.

    Raises ConfigError if `out` holds results of a different config (unless overwrite).
    """
    identity = experiment_identity(cfg)
    previous = read_json(out / "experiment.json")
    if previous is not None and not _same_experiment(previous, identity):
        if not cfg["overwrite"]:
            raise ConfigError(
                f"{out} holds results of a different config (experiment.json differs); "
                "pass overwrite=true to replace them, or choose another out=")
        shutil.rmtree(out / "runs", ignore_errors=True)
    todo, done = {}, []
    for spec in compositions(cfg):
        for seed in range(cfg["first_seed"], cfg["first_seed"] + cfg["seeds"]):
            name = f"agent={spec['name']}/seed={seed}"
            digest = run_hash(cfg["env"], spec, cfg["steps"], seed)
            meta = run_status(out, spec["name"], seed)
            if meta is not None and meta.get("hash") == digest:
                done.append(name)
                continue
            if meta is not None and not cfg["overwrite"]:
                raise ConfigError(f"{out}/runs/{name} holds a run of a different config; "
                                  "pass overwrite=true to replace it")
            todo.setdefault(spec["name"], (spec, []))[1].append((seed, digest))
    check_memory([spec for spec, _ in todo.values()], cfg["env"].get("dims", 2))
    batches = []
    workers = cfg["workers"] or os.cpu_count() or 1
    per_worker = max(1, math.ceil(workers / max(1, len(todo))))
    for spec, runs in todo.values():
        size = cfg["batch_size"] or math.ceil(len(runs) / per_worker)
        size = max(1, min(size, _memory_cap(spec, cfg["env"].get("dims", 2))))
        for start in range(0, len(runs), size):
            chunk = runs[start:start + size]
            batches.append({"spec": spec, "env": cfg["env"], "steps": cfg["steps"],
                            "seeds": [s for s, _ in chunk], "hashes": [h for _, h in chunk]})
    return batches, done


def q_bytes_per_run(spec: dict, dims: int = 2) -> int:
    """The float32 Q-values one run of a Shepherd composition holds (0 for other kinds)."""
    if spec["kind"] not in ("shepherd", "multi"):
        return 0
    # D axes, A = 2D + 1 actions, V^D velocity cells
    d, a = dims, 2 * dims + 1
    v = spec.get("velocity_bins", 1) ** d
    if spec.get("shared"):  # (3^D V^D, A, (2N-1)^D) per run
        return sum(3 ** d * v * a * (2 * n - 1) ** d * 4 for n in spec["resolutions"])
    return sum(n ** d * v * a * n ** d * 4 for n in spec["resolutions"])  # (N^D V^D, A, N^D)


def _memory_cap(spec: dict, dims: int = 2) -> int:
    if spec["kind"] in DEEP_KINDS:  # trained one by one anyway: a run per batch is written
        return 1                     # when done and times itself (wall_seconds)
    per_run = q_bytes_per_run(spec, dims)
    if per_run == 0:
        return 1024
    return max(1, Q_BYTES_PER_BATCH // per_run)


def check_memory(specs: list[dict], dims: int, memory: int | None = None) -> None:
    """Refuse, before any run starts, a composition one run of which cannot fit in memory."""
    if memory is None:
        try:
            memory = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
        except (ValueError, OSError, AttributeError):  # not on this platform: no check
            return
    for spec in specs:
        need = q_bytes_per_run(spec, dims)
        if need > memory:
            raise ConfigError(
                f"composition {spec['name']}: one run's Q-values need {need / 2**30:.1f} GiB, "
                f"more than this machine's {memory / 2**30:.1f} GiB; use agent.shared=true "
                f"or fewer agent.velocity_bins, or a lower resolution")


def environment() -> dict:
    """Package versions and the git commit, recorded in every run.json."""
    import numpy
    import pyarrow

    from shepherd import kernels

    commit = None
    try:
        commit = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True,
                                cwd=Path(__file__).parent, timeout=5).stdout.strip() or None
    except (OSError, subprocess.SubprocessError):
        pass
    return {"shepherd": __version__, "python": platform.python_version(),
            "numpy": numpy.__version__, "pyarrow": pyarrow.__version__,
            "numba": None if kernels.numba is None else kernels.numba.__version__,
            "git_commit": commit}


_PROGRESS = None  # a worker's queue for progress messages (set by the pool initializer)


def _init_worker(queue) -> None:
    global _PROGRESS
    _PROGRESS = queue


def execute_batch(batch: dict, out: str, versions: dict, progress=None) -> dict:
    """Run one batch (one composition, several seeds in lockstep) and write its runs.

    Returns {"ok": True, "runs": [...]} or {"ok": False, "runs": [...], "error": text}; an
    error never escapes, so one failing batch does not stop the others.
    """
    from shepherd.env.rules import Rules
    from shepherd.runner import run_batch

    spec, seeds = batch["spec"], batch["seeds"]
    names = [f"agent={spec['name']}/seed={s}" for s in seeds]
    queue = progress or _PROGRESS
    start = time.time()
    try:
        kernels = None  # which of shepherd.kernels ran (the same bytes either way)
        if spec["kind"] in DEEP_KINDS:  # sb3 owns its loop: the seeds train one by one
            from shepherd.deep import run_deep

            report = None if queue is None else queue.put
            trace = run_deep(spec, batch["env"], seeds, batch["steps"], progress=report)
        else:
            env = make_env(batch["env"], len(seeds))
            rules = Rules(**{k: v for k, v in batch["env"].items() if k != "name"})
            agent = make_agent(spec, rules, seeds)
            kernels = getattr(agent, "kernels", None)
            report = None if queue is None else (lambda t: queue.put(len(seeds) * 1000))
            trace = run_batch(agent, env, seeds, batch["steps"], progress=report)
        if queue is not None:
            queue.put(len(seeds) * (batch["steps"] % 1000))
        wall = time.time() - start
        for i, (seed, digest) in enumerate(zip(seeds, batch["hashes"])):
            table = steps_table(trace.reward[:, i], trace.green[:, i], trace.red[:, i],
                                trace.reset[:, i])
            meta = {"hash": digest, "config": {"env": batch["env"], "agent": spec,
                                               "steps": batch["steps"]},
                    "versions": versions, "kernels": kernels,
                    "wall_seconds": round(wall, 3), "batch_seeds": seeds}
            write_run(Path(out), spec["name"], seed, table, meta)
        return {"ok": True, "runs": names, "steps": len(seeds) * batch["steps"]}
    except Exception as err:  # reported with its runs; the sweep goes on
        return {"ok": False, "runs": names, "error": f"{type(err).__name__}: {err}",
                "traceback": traceback.format_exc()}


def run_sweep(cfg: dict, out: Path, echo=print) -> Outcome:
    """Run every unfinished run of the experiment into `out`; resumable, never mixing configs."""
    out = Path(out)
    batches, done = plan(cfg, out)  # first: a refused config leaves no folder behind
    _check_writable(out)
    identity = experiment_identity(cfg)
    write_json(out / "experiment.json", {"identity": identity, "seeds": cfg["seeds"],
                                          "config": cfg})
    outcome = Outcome(skipped=done)
    total = sum(len(b["seeds"]) * b["steps"] for b in batches)
    echo(f"{len(done)} run(s) already done, {sum(len(b['seeds']) for b in batches)} to run "
         f"in {len(batches)} batch(es) -> {out}")
    start = time.time()
    if batches:
        versions = environment()
        runner = _run_ray if cfg["backend"] == "ray" else _run_local
        runner(cfg, batches, out, versions, outcome, total)
    outcome.wall = time.time() - start
    return outcome


def _check_writable(out: Path) -> None:
    try:
        out.mkdir(parents=True, exist_ok=True)
        probe = out / f".write-probe-{os.getpid()}"
        probe.write_text("")
        probe.unlink()
    except OSError as err:
        raise ConfigError(f"out={out} is not a writable folder ({err.strerror})") from None


def _record(result: dict, outcome: Outcome, echo=print, bar=None) -> None:
    if result["ok"]:
        outcome.finished.extend(result["runs"])
    else:
        for name in result["runs"]:
            outcome.failed[name] = result["error"]
        echo(f"error in {', '.join(result['runs'])}: {result['error']}", file=sys.stderr)
    if bar is not None:
        bar.set_postfix_str(f"runs done {len(outcome.finished)}/{bar.runs}"
                            + (f", failed {len(outcome.failed)}" if outcome.failed else ""))


def _progress_bar(total: int, runs: int):
    """One bar in the parent: run-steps done, steps/s and ETA, runs done."""
    from tqdm import tqdm

    bar = tqdm(total=total, unit="step", unit_scale=True, dynamic_ncols=True,
               desc="run-steps", disable=None, file=sys.stderr)
    bar.runs = runs
    return bar


def _run_local(cfg, batches, out, versions, outcome, total) -> None:
    workers = min(cfg["workers"] or os.cpu_count() or 1, len(batches))
    bar = _progress_bar(total, sum(len(b["seeds"]) for b in batches))
    try:
        if workers == 1:  # in-process: no pool start-up for a single stream of batches
            class Direct:
                put = staticmethod(bar.update)
            for batch in batches:
                _record(execute_batch(batch, str(out), versions, Direct), outcome, _echo(bar),
                        bar)
            return
        context = get_context("spawn")
        queue = context.Queue()
        with ProcessPoolExecutor(workers, mp_context=context, initializer=_init_worker,
                                 initargs=(queue,)) as pool:
            pending = {pool.submit(execute_batch, b, str(out), versions) for b in batches}
            try:
                while pending:
                    finished, pending = wait(pending, timeout=0.2, return_when=FIRST_COMPLETED)
                    _drain(queue, bar)
                    for future in finished:
                        _record(future.result(), outcome, _echo(bar), bar)
            except KeyboardInterrupt:
                outcome.interrupted = True
                pool.shutdown(wait=False, cancel_futures=True)
                raise
    except KeyboardInterrupt:
        outcome.interrupted = True
    finally:
        bar.close()


def _drain(queue, bar) -> None:
    import queue as queues

    while True:
        try:
            bar.update(queue.get_nowait())
        except queues.Empty:
            return


def _echo(bar):
    def echo(text, file=sys.stdout):
        bar.write(text, file=file)
    return echo


def _run_ray(cfg, batches, out, versions, outcome, total) -> None:
    try:
        import ray
    except ImportError:
        raise ConfigError("backend=ray needs Ray: python -m pip install -e '.[ray]'") from None
    if not ray.is_initialized():
        ray.init(address=cfg["ray"]["address"], include_dashboard=False,
                 log_to_driver=False, ignore_reinit_error=True)
    remote = ray.remote(execute_batch)
    bar = _progress_bar(total, sum(len(b["seeds"]) for b in batches))
    refs = {remote.remote(b, str(out.resolve()), versions): b for b in batches}
    try:
        pending = list(refs)
        while pending:
            ready, pending = ray.wait(pending, num_returns=1)
            for ref in ready:
                result = ray.get(ref)
                bar.update(len(refs[ref]["seeds"]) * refs[ref]["steps"])
                _record(result, outcome, _echo(bar), bar)
    except KeyboardInterrupt:
        outcome.interrupted = True
        for ref in refs:
            ray.cancel(ref, force=True)
    finally:
        bar.close()
