"""Worker processes for a sweep: stopped at once on Ctrl-C or SIGTERM, dying with their
parent, and surviving the death of one of them (OOM killer, segfault).

`concurrent.futures.ProcessPoolExecutor` does none of these: a dead worker breaks the whole
pool, Ctrl-C leaves queued tasks running, and its workers outlive a killed parent. Here
each worker has its own pipe, so the parent always knows which task a worker holds, and
waits on the pipes and the processes' sentinels together. loky (joblib's executor)
detects a dead worker but then fails every running and queued task, the live workers'
too (loky 3.7, measured by bench/loky_pool.py): one OOM kill would cost every batch in
flight, so it is not used.
"""

from __future__ import annotations

import ctypes
import os
import signal
import sys
import threading
from collections import deque
from dataclasses import dataclass
from multiprocessing import connection, get_context

PR_SET_PDEATHSIG = 1  # linux/prctl.h
GRACE_SECONDS = 2.0  # how long a terminated worker gets before SIGKILL


class Interrupted(KeyboardInterrupt):
    """Ctrl-C or SIGTERM reached the sweep."""


def die_with_parent(parent: int) -> None:
    """Make this process exit when `parent` does: the kernel's parent-death signal on
    Linux, and a thread that watches the parent elsewhere (and as a second line)."""
    if sys.platform.startswith("linux"):
        try:
            ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGKILL)
        except (OSError, AttributeError):
            pass
    if os.getppid() != parent:  # the parent died before the signal was armed
        os._exit(1)

    def watch() -> None:
        while True:
            threading.Event().wait(1.0)
            if os.getppid() != parent:
                os._exit(1)

    threading.Thread(target=watch, daemon=True).start()


def _serve(conn, work, parent: int) -> None:
    """A worker's loop: receive (index, task); send ("progress", n) now and then, and
    ("done", index, result) at the end."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # a terminal's Ctrl-C hits the whole group:
    signal.signal(signal.SIGTERM, signal.SIG_DFL)  # the parent decides and terminates us
    die_with_parent(parent)
    while True:
        message = conn.recv()
        if message is None:
            return
        index, task = message
        result = work(task, progress=lambda n: conn.send(("progress", n)))
        conn.send(("done", index, result))


@dataclass
class _Worker:
    process: object
    conn: object
    task: int | None = None  # index of the task it holds


def describe_exit(code: int | None) -> str:
    if code is not None and code < 0:
        try:
            return f"was killed by {signal.Signals(-code).name}"
        except ValueError:
            return f"was killed by signal {-code}"
    return f"exited with code {code}"


class Pool:
    """`workers` processes running `work(task, progress=callable)` on a list of tasks.

    Args:
        work: a picklable module-level function; returns a picklable result.
        workers: how many processes run at once.
    """

    def __init__(self, work, workers: int):
        self.work, self.size = work, workers
        self.context = get_context("spawn")  # no fork of a parent holding threads and locks
        self.workers: list[_Worker] = []

    def _start(self) -> _Worker:
        parent_end, child_end = self.context.Pipe()
        process = self.context.Process(
            target=_serve, args=(child_end, self.work, os.getpid()), daemon=True
        )
        process.start()
        child_end.close()
        worker = _Worker(process, parent_end)
        self.workers.append(worker)
        return worker

    def run(self, tasks: list, on_result, on_progress, on_death) -> None:
        """Run every task; call on_result(index, result), on_progress(n) and, for a task
        whose worker died, on_death(index, why); a fresh worker replaces a dead one."""
        queue = deque(range(len(tasks)))
        try:
            while queue or any(w.task is not None for w in self.workers):
                for worker in self.workers:
                    if worker.task is None and queue:
                        worker.task = queue.popleft()
                        worker.conn.send((worker.task, tasks[worker.task]))
                while queue and len(self.workers) < self.size:
                    worker = self._start()
                    worker.task = queue.popleft()
                    worker.conn.send((worker.task, tasks[worker.task]))
                self._wait(on_result, on_progress, on_death)
        finally:
            self.close()

    def _wait(self, on_result, on_progress, on_death) -> None:
        busy = [w for w in self.workers if w.task is not None]
        ready = set(
            connection.wait(
                [w.conn for w in busy] + [w.process.sentinel for w in busy], timeout=0.5
            )
        )
        for worker in busy:
            try:
                while worker.conn.poll():  # read what it sent before looking at its death
                    message = worker.conn.recv()
                    if message[0] == "progress":
                        on_progress(message[1])
                    else:
                        worker.task = None
                        on_result(message[1], message[2])
            except (EOFError, OSError):
                pass
            if worker.process.sentinel in ready or not worker.process.is_alive():
                worker.process.join(0.1)
                if worker.task is not None:
                    on_death(
                        worker.task, f"its worker process {describe_exit(worker.process.exitcode)}"
                    )
                worker.conn.close()
                self.workers.remove(worker)

    def close(self) -> None:
        """Stop every worker: SIGTERM, then SIGKILL after GRACE_SECONDS."""
        for worker in self.workers:
            if worker.task is None and worker.process.is_alive():
                try:
                    worker.conn.send(None)
                except OSError:
                    pass
            else:
                worker.process.terminate()
        for worker in self.workers:
            worker.process.join(GRACE_SECONDS)
            if worker.process.is_alive():
                worker.process.kill()
                worker.process.join(1.0)
            worker.conn.close()
        self.workers = []

    def kill(self) -> None:
        """SIGKILL every worker now (a second Ctrl-C)."""
        for worker in self.workers:
            if worker.process.is_alive():
                worker.process.kill()
