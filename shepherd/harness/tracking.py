"""Log each run a sweep finishes to TensorBoard or MLflow, read back from its stored
steps.parquet, so the tracked curves are the stored ones (config key `tracking`)."""

from __future__ import annotations

import json
import os
import re
import socket
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq

from shepherd.harness.store import TEMP_MARK, StoredRun, flat, run_dir, verify_run

#: The tracked scalars: each is the sum of a window's steps of a stored column, but the
#: cumulative reward, the sum of all steps so far.
SCALARS = {"reward": "reward", "greens": "green", "reds": "red", "resets": "reset"}
CUMULATIVE = "cumulative_reward"
MLFLOW_BATCH = 1000  # MLflow's most metrics in one log_batch call (100 params)


@dataclass
class TrackedRun:
    """One stored run as the trackers log it: `name` is `<composition>/seed=<s>`, `series`
    maps each scalar to its values at `steps` (env steps done, shape (T,))."""

    composition: str
    seed: int
    digest: str
    params: dict
    steps: np.ndarray
    series: dict

    @property
    def name(self) -> str:
        return f"{self.composition}/seed={self.seed}"


def windows(path: Path, every: int) -> tuple[np.ndarray, dict]:
    """The windowed sums of a steps file: window ends (steps done, the last window may be
    shorter) and each scalar's sum over its window; the cumulative reward at each end."""
    table = pq.read_table(path, columns=list(SCALARS.values()))
    rows = table.num_rows
    starts = np.arange(0, rows, every)
    series = {}
    for tag, column in SCALARS.items():
        values = table.column(column).to_numpy().astype(np.float64)
        series[tag] = np.add.reduceat(values, starts) if rows else values
    series[CUMULATIVE] = np.cumsum(series["reward"])
    return np.minimum(starts + every, rows), series


def read_run(out: Path, composition: str, seed: int, every: int) -> TrackedRun:
    """A finished run of the store as a TrackedRun (StoreError if it is not finished)."""
    directory = run_dir(out, composition, seed)
    meta = verify_run(directory, composition, seed)
    steps, series = windows(StoredRun(composition, seed, directory, meta).path, every)
    config = meta["config"]
    params = {
        "composition": composition,
        "seed": seed,
        "steps": config.get("steps"),
        "hash": meta.get("hash"),
        **flat({"agent": config.get("agent") or {}, "env": config.get("env") or {}}),
    }
    return TrackedRun(composition, seed, str(meta.get("hash")), params, steps, series)


def _text(value) -> str:
    return value if isinstance(value, str) else json.dumps(value, sort_keys=True)


class TensorBoardSink:
    """One TensorBoard run (folder `<dir>/<composition>/seed=<s>`) per stored run, written
    with tensorboard's own protos: scalars, the hparams plugin's session and the config as
    text. The event file's name carries the run hash, so a run is written once."""

    def __init__(self, root: Path):
        self.root = Path(root)
        self.where = str(self.root)

    def _folder(self, run: TrackedRun) -> Path:
        return self.root / run.composition / f"seed={run.seed}"

    def _mark(self, run: TrackedRun) -> str:
        return f".shepherd-{run.digest}"

    def logged(self, run: TrackedRun) -> bool:
        return any(self._folder(run).glob(f"events.out.tfevents.*{self._mark(run)}"))

    @staticmethod
    def _events(run: TrackedRun) -> list:
        """The run's events: the file version, its hparams session and config text at step
        0, then one summary of every scalar per window end."""
        from tensorboard.compat.proto.event_pb2 import Event
        from tensorboard.compat.proto.summary_pb2 import Summary
        from tensorboard.plugins.hparams.summary_v2 import hparams_pb
        from tensorboard.plugins.text.summary_v2 import text_pb

        now = time.time()
        hparams = {
            k: v if isinstance(v, (bool, int, float, str)) else _text(v)
            for k, v in run.params.items()
        }
        text = "\n".join(f"    {k}: {_text(v)}" for k, v in run.params.items())  # markdown code
        events = [
            Event(wall_time=now, file_version="brain.Event:2"),
            Event(wall_time=now, step=0, summary=hparams_pb(hparams, trial_id=run.name)),
            Event(wall_time=now, step=0, summary=text_pb("config", text)),
        ]
        for i, step in enumerate(run.steps.tolist()):
            values = [Summary.Value(tag=t, simple_value=float(s[i])) for t, s in run.series.items()]
            events.append(Event(wall_time=now, step=step, summary=Summary(value=values)))
        return events

    def log(self, run: TrackedRun) -> None:
        """Write the run's event file whole under a temp name, then rename it into place
        (TensorBoard reads every tfevents file it finds), replacing a redone run's."""
        from tensorboard.summary.writer.record_writer import RecordWriter

        events = self._events(run)
        folder = self._folder(run)
        folder.mkdir(parents=True, exist_ok=True)
        stale = list(folder.glob("events.out.tfevents.*.shepherd-*"))  # a redone run's
        name = f"events.out.tfevents.{int(time.time())}.{socket.gethostname()}{self._mark(run)}"
        temp = folder / f"{self._mark(run)}{TEMP_MARK}{os.getpid()}"  # not read as events
        try:
            with open(temp, "wb") as handle:
                writer = RecordWriter(handle)
                for event in events:
                    writer.write(event.SerializeToString())
                handle.flush()
                os.fsync(handle.fileno())
            os.replace(temp, folder / name)
        finally:
            temp.unlink(missing_ok=True)
        for path in stale:
            path.unlink(missing_ok=True)


class MlflowSink:
    """One MLflow run (named `<composition>/seed=<s>`) per stored run, in experiment
    `experiment`: its config as params and tags, the scalars as metric histories. A run
    is found again by its tag shepherd.hash, so it is logged once per store."""

    def __init__(self, uri: str, experiment: str, artifacts: str | None = None):
        self.where, self.experiment, self.artifacts = uri, experiment, artifacts
        self._client, self._id = None, None

    def _ready(self):
        if self._client is None:
            from mlflow.tracking import MlflowClient

            client = MlflowClient(tracking_uri=self.where)
            found = client.get_experiment_by_name(self.experiment)
            self._id = (
                found.experiment_id
                if found
                else client.create_experiment(self.experiment, artifact_location=self.artifacts)
            )
            self._client = client
        return self._client

    def logged(self, run: TrackedRun) -> bool:
        found = self._ready().search_runs(
            [self._id], filter_string=f"tags.`shepherd.hash` = '{run.digest}'"
        )
        return any(r.info.status == "FINISHED" for r in found)

    def log(self, run: TrackedRun) -> None:
        from mlflow.entities import Metric, Param

        client = self._ready()
        tags = {
            "shepherd.hash": run.digest,
            "shepherd.composition": run.composition,
            "shepherd.seed": str(run.seed),
        }
        made = client.create_run(self._id, run_name=run.name, tags=tags)
        stamp = int(time.time() * 1000)
        params = [Param(k, _text(v)[:6000]) for k, v in run.params.items()]
        metrics = [
            Metric(tag, float(values[i]), stamp, step)
            for i, step in enumerate(run.steps.tolist())
            for tag, values in run.series.items()
        ]
        try:
            for i in range(0, len(params), 100):
                client.log_batch(made.info.run_id, params=params[i : i + 100])
            for i in range(0, len(metrics), MLFLOW_BATCH):
                client.log_batch(made.info.run_id, metrics=metrics[i : i + MLFLOW_BATCH])
        except Exception:
            client.set_terminated(made.info.run_id, "FAILED")  # not taken as logged
            raise
        client.set_terminated(made.info.run_id, "FINISHED")


def _mlflow_store(where: str) -> tuple[str, str | None]:
    """(tracking URI, artifact location): a URI as given (scheme:...) with its server's
    artifacts, else a folder for a SQLite store mlflow.db and artifacts/ in it (MLflow 3
    refuses its plain-folder store unless told to; its default artifact folder is the
    working directory's)."""
    if re.match(r"^[A-Za-z][A-Za-z0-9+.-]+:", where):
        return where, None
    folder = Path(where).resolve()
    folder.mkdir(parents=True, exist_ok=True)
    return f"sqlite:///{folder / 'mlflow.db'}", (folder / "artifacts").as_uri()


class Tracker:
    """Logs the runs of the sweep's finished batches; a failure is one console line and
    turns tracking off for the rest of the sweep (the stored runs are untouched)."""

    def __init__(self, sink, out: Path, every: int, echo=print):
        self.sink, self.out, self.every, self.echo = sink, Path(out), every, echo
        self.broken = False

    def record(self, batch: dict) -> None:
        """Log the runs of a finished batch (a `Plan.batches` entry) not yet logged."""
        for seed in batch["seeds"]:
            if self.broken:
                return
            name = f"{batch['spec']['name']}/seed={seed}"
            try:
                run = read_run(self.out, batch["spec"]["name"], seed, self.every)
                if not self.sink.logged(run):
                    self.sink.log(run)
            except Exception as err:  # disk, URI, server: the results are kept regardless
                self.broken = True
                self.echo(
                    f"tracking: could not log {name} to {self.sink.where} "
                    f"({type(err).__name__}: {str(err).splitlines()[0] if str(err) else ''}); "
                    "tracking is off for the rest of this sweep, the results are kept",
                    file=sys.stderr,
                )


def tracker(cfg: dict, out: Path, echo=print) -> Tracker | None:
    """The Tracker that cfg's `tracking` asks for, None for backend none."""
    tracking = cfg.get("tracking") or {}
    backend = tracking.get("backend", "none")
    if backend == "none":
        return None
    out = Path(out)
    if backend == "tensorboard":
        sink = TensorBoardSink(Path(tracking.get("dir") or out / "tensorboard"))
    else:
        where = tracking.get("dir") or str(out / "mlruns")
        try:
            uri, artifacts = _mlflow_store(where)
        except OSError as err:
            echo(f"tracking: cannot use {where} ({err}); tracking is off", file=sys.stderr)
            return None
        experiment = tracking.get("experiment") or cfg["experiment"]["name"]
        sink = MlflowSink(uri, experiment, artifacts)
    return Tracker(sink, out, tracking.get("every", 1000), echo)
