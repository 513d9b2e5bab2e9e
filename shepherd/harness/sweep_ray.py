"""The Ray backend: a sweep's batches as Ray tasks on a local instance or a cluster, the
results folder shared by every node; a batch lost with its node is sent again."""

from __future__ import annotations

import socket
import sys
import uuid
from pathlib import Path

from shepherd.harness.batch import batch_names, execute_batch
from shepherd.harness.pool import Interrupted
from shepherd.harness.schema import ConfigError
from shepherd.harness.store_layout import TEMP_MARK
from shepherd.harness.sweep_driver import echo_to, interruptible, progress_bar, record_result

# A batch lost with its worker or node is sent again up to RAY_RETRIES times, then its
# runs are reported as failed. The driver resends it, not Ray (max_retries=0): Ray's own
# retries are silent, and a resend is said on the console with the runs it holds. A resend
# is safe: runs are written by rename, a run without _run.json is unfinished, and a rerun
# writes the same bytes.
RAY_RETRIES = 2


SHARED_MARK = f".ray-sweep{TEMP_MARK}"  # a temp name: clean_temp removes one a kill left


def _ray_batch(task: tuple, mark: str) -> dict:
    """execute_batch on a Ray worker, once it sees the driver's results folder: a node
    without it would write its runs into a folder of its own, lost to the sweep."""
    batch, out = task[:2]
    if not (Path(out) / mark).is_file():
        return {
            "ok": False,
            "runs": batch_names(batch),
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


def run_ray(cfg, batches, out, versions, outcome, track=None, trial=None) -> None:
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
    bar = progress_bar(batches, cfg.get("progress_every", 0))
    live = track.spec() if track is not None else None
    where = (str(out), versions, mark.name, live, trial)
    results = _ray_results(ray, batches, where, echo_to(bar))
    try:
        with interruptible(lambda: None):
            for batch, result in results:
                bar.update(len(batch["seeds"]) * batch["steps"])
                record_result(result, outcome, echo_to(bar), bar, batch, track)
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
    # live: the Tracker's spec; trial: a search trial's (trial_watch.py); each may be None
    out, versions, mark, live, trial = (*where, None, None)[:5]
    refs, sent = {}, [0] * len(batches)

    def send(index: int) -> None:
        refs[remote.remote((batches[index], out, versions, live, trial), mark)] = index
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
            names = ", ".join(batch_names(batch))
            echo(f"{why}: sending {names} again ({sent} of {RAY_RETRIES})", file=sys.stderr)
            return None
        return {"ok": False, "runs": batch_names(batch), "error": f"{why}, sent {sent} times"}
    except ray.exceptions.RayError as err:  # e.g. a node where shepherd does not import
        error = f"{type(err).__name__}: {str(err).strip().splitlines()[-1]}"
        return {"ok": False, "runs": batch_names(batch), "error": error}
