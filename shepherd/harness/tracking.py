"""Log a sweep's runs to TensorBoard or MLflow as they run (config key `tracking`).

The worker that runs a batch logs a point every `tracking.every` steps, from the arrays
it is about to store and at the wall time it got there (`LiveBatch`, the watch that
`run_batch` and the deep runs call). The sweep logs, from its stored steps.parquet, any
finished run that is not tracked yet: an earlier sweep's, or one whose live logging
failed (`Tracker`). Either way a point is the sum of its window's steps, so the tracked
curves are the stored ones; tracking never writes into the store."""

from __future__ import annotations

import contextlib
import sys
from pathlib import Path

from shepherd.harness.store import (
    StoreError,
    read_experiment,
    run_dir,
    verify_run,
)
from shepherd.harness.tracking_live import LiveBatch, make_sink
from shepherd.harness.tracking_mlflow import (
    MLFLOW_BATCH,
    MLFLOW_RETRIES,
    MLFLOW_TIMEOUT,
    PROBE_TIMEOUT,
    TIMEOUT_KEYS,
    MlflowSink,
    _mlflow_store,
    mlflow_limits,
    probe_limits,
    quiet_store,
)
from shepherd.harness.tracking_shared import (
    CUMULATIVE,
    FLUSH_SECONDS,
    SCALARS,
    TAGS,
    RunInfo,
    Windows,
    _first_line,
    batch_runs,
    run_info,
    source_tags,
    stored_columns,
)
from shepherd.harness.tracking_tensorboard import TensorBoardSink

# The parts, one job each: tracking_shared (tags, names, windows), tracking_tensorboard,
# tracking_mlflow (the sinks), tracking_live (a worker's LiveBatch); here the sweep's side.
__all__ = [
    "CUMULATIVE",
    "FLUSH_SECONDS",
    "LiveBatch",
    "MLFLOW_BATCH",
    "MLFLOW_RETRIES",
    "MLFLOW_TIMEOUT",
    "MlflowSink",
    "PROBE_TIMEOUT",
    "RunInfo",
    "SCALARS",
    "TAGS",
    "TIMEOUT_KEYS",
    "TensorBoardSink",
    "Windows",
    "batch_runs",
    "make_sink",
    "mlflow_limits",
    "probe_limits",
    "quiet_store",
    "run_info",
    "source_tags",
    "stored_columns",
    "Tracker",
    "log_report",
    "tracker",
]


class Tracker:
    """The sweep's side of tracking: it hands the workers the sink's spec, says a live
    logging failure in one line, and logs from the store each finished run not tracked
    yet. A failure turns tracking off for the rest of the sweep; the stored runs are
    untouched either way."""

    def __init__(self, sink, out: Path, every: int, tags: dict | None = None, echo=print):
        self.sink, self.out, self.every, self.echo = sink, Path(out), every, echo
        self.tags = tags or {}
        self.broken = False

    def spec(self) -> dict | None:
        """What a worker needs to log its batch live; None once tracking is off."""
        if self.broken:
            return None
        return {**self.sink.spec(), "every": self.every, "tags": self.tags}

    def _off(self, why: str) -> None:
        if not self.broken:
            self.broken = True
            self.echo(
                f"tracking: {why}; tracking is off for the rest of this sweep, "
                "the results are kept",
                file=sys.stderr,
            )

    def record(self, batch: dict, result: dict | None = None) -> None:
        """After a finished batch: its live failure said, its runs not logged live logged."""
        result = result or {}
        if result.get("tracking_error"):
            self._off(result["tracking_error"])
        live = set(result.get("tracked") or [])
        self.catch_up([(batch["spec"]["name"], s) for s in batch["seeds"] if s not in live])

    def catch_up(self, runs: list[tuple[str, int]]) -> int:
        """Log the finished runs (composition, seed) not tracked yet, from their stored
        steps; their points' wall times spread over the batch's recorded wall seconds,
        ending when the steps file was written. Returns how many were logged."""
        count = 0
        for composition, seed in runs:
            if self.broken:
                break
            try:
                if self._log_stored(composition, seed):
                    count += 1
            except Exception as err:  # disk, URI, server: the results are kept regardless
                self._off(
                    f"could not log {composition}/seed={seed} to {self.sink.where} "
                    f"({_first_line(err)})"
                )
        return count

    def _log_stored(self, composition: str, seed: int) -> bool:
        directory = run_dir(self.out, composition, seed)
        try:
            meta = verify_run(directory, composition, seed)
        except StoreError:
            return False  # not finished: nothing to log
        tags = source_tags(
            meta.get("versions"), (read_experiment(self.out) or {}).get("invocation")
        )
        run = run_info(meta["config"], composition, seed, meta.get("hash"), {**self.tags, **tags})
        if self.sink.logged(run):
            return False
        path = directory / "steps.parquet"
        columns = stored_columns(path)
        points = Windows(run.steps, self.every).points(columns, run.steps)
        end = path.stat().st_mtime
        wall = float(meta.get("wall_seconds") or 0.0)
        handle = self.sink.open(run)
        try:
            for step, values in points:
                handle.log(step, values, end - wall * (1 - step / max(run.steps, 1)))
        except Exception:
            with contextlib.suppress(Exception):
                handle.close(False)
            raise
        handle.close(True)
        return True

    def log_report(self, report: Path) -> None:
        """The written report as the experiment's artifacts (MLflow only)."""
        if self.broken or not hasattr(self.sink, "log_report"):
            return
        try:
            self.sink.log_report(Path(report))
        except Exception as err:
            self._off(f"could not log the report to {self.sink.where} ({_first_line(err)})")


def log_report(cfg: dict, out: Path, report: Path, echo=print) -> None:
    """A written report as its experiment's MLflow artifacts (tracking=mlflow only)."""
    if (cfg.get("tracking") or {}).get("backend") != "mlflow":
        return
    track = tracker(cfg, out, echo)
    if track is not None:
        track.log_report(report)


def tracker(cfg: dict, out: Path, echo=print, versions: dict | None = None) -> Tracker | None:
    """The Tracker that cfg's `tracking` asks for, None for backend none or a tracker that
    cannot be reached (said in one line: the sweep runs without it)."""
    tracking = cfg.get("tracking") or {}
    backend = tracking.get("backend", "none")
    if backend == "none":
        return None
    out = Path(out)
    invocation = (read_experiment(out) or {}).get("invocation") if out.exists() else None
    tags = source_tags(versions, invocation)
    if backend == "tensorboard":  # absolute: a Ray node's worker has another folder
        sink = TensorBoardSink(Path(tracking.get("dir") or out / "tensorboard").absolute())
    else:
        mlflow_limits()
        where = tracking.get("dir") or str(out / "mlruns")
        try:
            uri, artifacts = _mlflow_store(where)
        except OSError as err:
            echo(f"tracking: cannot use {where} ({err}); tracking is off", file=sys.stderr)
            return None
        experiment = tracking.get("experiment") or cfg["experiment"]["name"]
        sink = MlflowSink(uri, experiment, artifacts)
        try:
            with probe_limits():  # reach it once, before any batch: a dead server costs seconds
                sink._ready()
        except Exception as err:
            echo(
                f"tracking: cannot reach MLflow at {uri} ({_first_line(err)}); "
                "tracking is off, the results are kept",
                file=sys.stderr,
            )
            return None
    return Tracker(sink, out, tracking.get("every", 1000), tags, echo)
