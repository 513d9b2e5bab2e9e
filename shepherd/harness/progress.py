"""A sweep's progress as a line every N seconds, for a stderr that is not a terminal
(SLURM, nohup, CI), where a tqdm bar would print nothing until the end."""

from __future__ import annotations

import sys
import threading
import time


def duration(seconds: float) -> str:
    """12s, 3m05s, 2h07m."""
    seconds = int(round(seconds))
    if seconds < 60:
        return f"{seconds}s"
    if seconds < 3600:
        return f"{seconds // 60}m{seconds % 60:02d}s"
    return f"{seconds // 3600}h{seconds % 3600 // 60:02d}m"


class ProgressLines:
    """tqdm's few methods the sweep calls (update, set_postfix_str, write, close), printing
    `progress: runs done 3/8, run-steps 120,000/400,000 (30%), 4,100 run-steps/s, ETA 1m25s`
    every `every` seconds from a timer thread, so a line comes even while no batch reports.

    Args:
        total: the sweep's run-steps to do.
        runs: its runs to do.
        every: seconds between lines (> 0).
        file: where the lines go (default stderr).
    """

    def __init__(self, total: int, runs: int, every: float, file=None):
        self.total, self.runs, self.every = total, runs, every
        self.file = sys.stderr if file is None else file
        self.done, self.start = 0, time.monotonic()
        self.postfix = f"runs done 0/{runs}"
        self._lock = threading.Lock()  # the timer thread and the sweep both write
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._tick, daemon=True, name="progress-lines")
        self._thread.start()

    def update(self, n: int = 1) -> None:
        with self._lock:
            self.done += n

    def set_postfix_str(self, text: str) -> None:
        with self._lock:
            self.postfix = text

    def line(self) -> str:
        with self._lock:
            done, postfix = self.done, self.postfix
        elapsed = time.monotonic() - self.start
        rate = done / elapsed if elapsed > 0 else 0.0
        eta = duration((self.total - done) / rate) if rate > 0 else "?"
        share = 100 * done / self.total if self.total else 100.0
        return (
            f"progress: {postfix}, run-steps {done:,}/{self.total:,} ({share:.0f}%), "
            f"{rate:,.0f} run-steps/s, ETA {eta}"
        )

    def write(self, text: str, file=None) -> None:
        with self._lock:
            print(text, file=file or sys.stdout, flush=True)

    def _tick(self) -> None:
        while not self._stop.wait(self.every):
            text = self.line()
            with self._lock:
                print(text, file=self.file, flush=True)

    def close(self) -> None:
        self._stop.set()
        self._thread.join()
