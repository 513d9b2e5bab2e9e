"""A batch's runs logged from its worker as it runs (tracking.py): `LiveBatch`."""

from __future__ import annotations

import contextlib
import time
from pathlib import Path

from shepherd.harness.tracking_mlflow import MlflowSink
from shepherd.harness.tracking_shared import (
    RunInfo,
    Windows,
    _columns,
    _first_line,
    batch_runs,
)
from shepherd.harness.tracking_tensorboard import TensorBoardSink


def make_sink(spec: dict):
    """The sink a `sink.spec()` describes (sent to the workers with each batch)."""
    if spec["backend"] == "tensorboard":
        return TensorBoardSink(Path(spec["dir"]))
    return MlflowSink(spec["uri"], spec["experiment"], spec["artifacts"])


class LiveBatch:
    """A batch's runs logged from the worker as the batch runs: called as `watch(trace,
    done)` every `every` steps by `run_batch` (each column (T, E)), or per run through
    `run(i)` by a deep run's recorder. A tracking failure never fails the batch: it stops
    the batch's logging and is kept in `error` (one line) for the sweep to say.

    Args:
        spec: the sink's `spec()`, with `every` and `tags` (`source_tags`).
        batch: the batch (`Plan.batches` entry) about to run.
    """

    def __init__(self, spec: dict, batch: dict):
        self.every = int(spec["every"])
        self.sink, self.error, self.tracked = None, None, []
        self.runs = batch_runs(batch, spec.get("tags") or {})
        self.open, self.windows = {}, {}
        run = None
        try:
            self.sink = make_sink(spec)
            for i, run in enumerate(self.runs):
                if not self.sink.logged(run):
                    self.open[i] = self.sink.open(run)
                    self.windows[i] = Windows(run.steps, self.every)
        except Exception as err:  # disk, URI, server
            self._fail(err, run)

    def _fail(self, err: Exception, run: RunInfo | None = None) -> None:
        name = f" {run.name}" if run is not None else ""
        where = self.sink.where if self.sink is not None else "the tracker"
        self.error = self.error or f"could not log{name} to {where} ({_first_line(err)})"
        self.abort()

    def update(self, i: int, columns: dict, done: int) -> None:
        """Log run i's points that `done` recorded steps complete."""
        handle = self.open.get(i)
        if handle is None:
            return
        try:
            now = time.time()
            for step, values in self.windows[i].points(columns, done):
                handle.log(step, values, now)
        except Exception as err:
            self._fail(err, self.runs[i])

    def __call__(self, trace, done: int) -> None:
        for i in list(self.open):
            self.update(i, _columns(trace, i), done)

    def run(self, i: int):
        """The watch of run i alone: called with a deep run's recorder (its `t` and (T,)
        columns reward, green, red, redealt)."""

        def watch(recorder) -> None:
            columns = {
                "reward": recorder.reward,
                "green": recorder.green,
                "red": recorder.red,
                "reset": recorder.redealt,
            }
            self.update(i, columns, recorder.t)

        watch.every = self.every
        return watch

    def finish(self, trace) -> None:
        """After the batch's runs are stored: log their last points and end them."""
        tracked = []
        for i in list(self.open):
            self.update(i, _columns(trace, i), self.runs[i].steps)
            handle = self.open.pop(i, None)
            if handle is None:
                continue
            try:
                handle.close(True)
                tracked.append(self.runs[i].seed)
            except Exception as err:
                self._fail(err, self.runs[i])
        self.tracked = tracked

    def abort(self) -> None:
        """The batch failed: end its runs as failed."""
        for handle in self.open.values():
            with contextlib.suppress(Exception):
                handle.close(False)
        self.open = {}
