"""The sweep's Ray backend (backend=ray): batches as Ray tasks on a local instance or a
cluster, a lost node's batches sent again, the results folder checked to be shared."""

from __future__ import annotations

import socket
import sys
import uuid
from pathlib import Path

from shepherd.harness.pool import Interrupted
from shepherd.harness.schema import ConfigError
from shepherd.harness.store import TEMP_MARK
from shepherd.harness.sweep import (
    _echo,
    _interruptible,
    _progress_bar,
    _record,
    execute_batch,
)
from shepherd.harness.tracking import tracker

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
    batch, out, _ = task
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


def run_ray(cfg, batches, out, versions, outcome) -> None:
    """The sweep's batches on Ray (a local instance, or the cluster `ray.address` names),
    recorded into `outcome` as they end; the results folder must be shared by every node."""
    try:
        import ray
    except ImportError:
        raise ConfigError("backend=ray needs Ray: python -m pip install -e '.[ray]'") from None
    _join_ray(ray, cfg["ray"]["address"])
    out = Path(out).resolve()  # the workers write here: the same path on every node
    mark = out / f"{SHARED_MARK}{uuid.uuid4().hex}"
    mark.write_text("the Ray workers of a running sweep look for this file\n")
    bar = _progress_bar(batches, cfg.get("progress_every", 0))
    track = tracker(cfg, out, _echo(bar))
    results = _ray_results(ray, batches, (str(out), versions, mark.name), _echo(bar))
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
    out, versions, mark = where
    refs, sent = {}, [0] * len(batches)

    def send(index: int) -> None:
        refs[remote.remote((batches[index], out, versions), mark)] = index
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
