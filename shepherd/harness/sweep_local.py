"""The local backend: a sweep's batches in this process (workers=1) or in a pool of worker
processes (shepherd/harness/pool.py)."""

from __future__ import annotations

import os
import threading

from shepherd.harness.batch import batch_names, execute_batch
from shepherd.harness.pool import GRACE_SECONDS, Interrupted, Pool
from shepherd.harness.sweep_driver import echo_to, interruptible, progress_bar, record_result


def on_a_thread(task: tuple, progress, execute=execute_batch) -> dict:
    """execute(task, progress) (execute_batch) on a thread while this one waits, so that a Ctrl-C is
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
            result["value"] = execute(task, report)
        except Interrupted:
            pass
        except BaseException as err:  # execute_batch keeps Exceptions; SystemExit, say
            runs = batch_names(task[0])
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


def run_local(
    cfg, batches, out, versions, outcome, track=None, trial=None, execute=execute_batch
) -> None:
    """The sweep's `batches` run by `execute` (execute_batch) on `workers` processes, or in
    this one for a single worker, recorded into `outcome` as they end; `trial`: a search
    trial's spec, sent with every batch (the one holding its seed reports)."""
    workers = min(cfg["workers"] or os.cpu_count() or 1, len(batches))
    bar = progress_bar(batches, cfg.get("progress_every", 0))
    live = track.spec() if track is not None else None
    tasks = [(b, str(out), versions, live, trial) for b in batches]

    def record(index, result):
        record_result(result, outcome, echo_to(bar), bar, batches[index], track)
        if track is not None and track.broken:  # the batches not sent yet go untracked
            tasks[:] = [(*task[:3], None, *task[4:]) for task in tasks]

    try:
        if workers == 1:  # in-process: no pool start-up for a single stream of batches
            with interruptible(lambda: None):
                for index, task in enumerate(tasks):
                    record(index, on_a_thread(task, bar.update, execute))
            return
        pool = Pool(execute, workers)

        def died(index, why):
            lost = {"ok": False, "runs": batch_names(batches[index]), "error": why}
            record_result(lost, outcome, echo_to(bar), bar)

        with interruptible(pool.kill):
            pool.run(tasks, record, bar.update, died)
    finally:
        bar.close()
