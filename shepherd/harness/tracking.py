"""Log a sweep's runs to TensorBoard or MLflow as they run (config key `tracking`).

The worker that runs a batch logs a point every `tracking.every` steps, from the arrays
it is about to store and at the wall time it got there (`LiveBatch`, the watch that
`run_batch` and the deep runs call). The sweep logs, from its stored steps.parquet, any
finished run that is not tracked yet: an earlier sweep's, or one whose live logging
failed (`Tracker`). Either way a point is the sum of its window's steps, so the tracked
curves are the stored ones; tracking never writes into the store.
"""

from __future__ import annotations

import contextlib
import json
import logging
import os
import re
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq

from shepherd.harness.store import (
    StoreError,
    flat,
    read_experiment,
    run_dir,
    verify_run,
    write_text,
)

#: Each tag's stored column (a point sums its window); charts/ the reward, counts/ catches
SCALARS = {
    "charts/reward": "reward",
    "counts/greens": "green",
    "counts/reds": "red",
    "counts/resets": "reset",
}
CUMULATIVE = "charts/cumulative_reward"  # the sum of all steps so far
TAGS = (*SCALARS, CUMULATIVE)
FLUSH_SECONDS = 5.0  # a live run reaches the tracker at least this often
MLFLOW_BATCH = 1000  # MLflow's most metrics in one log_batch call (100 params)
MLFLOW_TIMEOUT = 10  # seconds per HTTP request to a tracking server, and one retry
MLFLOW_RETRIES = 1
PROBE_TIMEOUT = 5  # the first request, before any batch: no retry


def _text(value) -> str:
    return value if isinstance(value, str) else json.dumps(value, sort_keys=True)


def _first_line(err: Exception) -> str:
    text = str(err).strip()
    return f"{type(err).__name__}: {text.splitlines()[0]}" if text else type(err).__name__


@dataclass
class RunInfo:
    """One run as the trackers name it: `name` is `<composition>/seed=<s>`; `params` its
    config flattened (composition, seed, steps, hash, agent.*, env.*); `tags` what ran it
    (git commit, command)."""

    composition: str
    seed: int
    digest: str
    steps: int
    params: dict
    tags: dict = field(default_factory=dict)

    @property
    def name(self) -> str:
        return f"{self.composition}/seed={self.seed}"


def run_info(config: dict, composition: str, seed: int, digest: str, tags: dict) -> RunInfo:
    """A RunInfo from a run's config ({"env", "agent", "steps"}, as _run.json holds it)."""
    params = {
        "composition": composition,
        "seed": seed,
        "steps": config.get("steps"),
        "hash": digest,
        **flat({"agent": config.get("agent") or {}, "env": config.get("env") or {}}),
    }
    return RunInfo(composition, seed, str(digest), int(config.get("steps") or 0), params, tags)


def batch_runs(batch: dict, tags: dict) -> list[RunInfo]:
    """The RunInfo of each run of a planned batch (`Plan.batches`)."""
    spec = batch["spec"]
    config = {"env": batch["env"], "agent": spec, "steps": batch["steps"]}
    return [
        run_info(config, spec["name"], seed, digest, tags)
        for seed, digest in zip(batch["seeds"], batch["hashes"])
    ]


def source_tags(versions: dict | None, invocation: dict | None) -> dict:
    """What ran a run, as MLflow's source tags: the git commit (mlflow.source.git.commit),
    the command (shepherd.command: `shepherd-run` and its Hydra overrides)."""
    tags = {"mlflow.source.name": "shepherd-run", "mlflow.source.type": "LOCAL"}
    versions, invocation = versions or {}, invocation or {}
    if versions.get("git_commit"):
        tags["mlflow.source.git.commit"] = versions["git_commit"]
        tags["shepherd.git_dirty"] = str(versions.get("git_dirty"))
    overrides = invocation.get("overrides")
    if overrides is not None:
        tags["shepherd.command"] = " ".join(["shepherd-run", *overrides])
    elif invocation.get("argv"):
        tags["shepherd.command"] = " ".join(invocation["argv"])
    return tags


class Windows:
    """A run's points as its steps come in: windows of `every` steps (the last one may be
    shorter), each point the window's sums and the cumulative reward, at step = its end."""

    def __init__(self, steps: int, every: int):
        self.steps, self.every = steps, every
        self.start, self.total = 0, 0.0

    def points(self, columns: dict, done: int) -> list[tuple[int, dict]]:
        """The points of the windows that `done` recorded steps complete, not given yet.

        Args:
            columns: each stored column ("reward", "green", "red", "reset"), shape (>= done,).
            done: steps recorded so far (the run's length: every window).
        """
        found = []
        while self.start < self.steps:
            end = min(self.start + self.every, self.steps)
            if end > done:
                break
            values = {
                tag: float(np.asarray(columns[column][self.start : end], np.float64).sum())
                for tag, column in SCALARS.items()
            }
            self.total += values["charts/reward"]
            values[CUMULATIVE] = self.total
            found.append((end, values))
            self.start = end
        return found


class TensorBoardSink:
    """One TensorBoard run, folder `<root>/<composition>/seed=<s>`, per run: its points as
    scalars, the hparams plugin's session (start, and end with its status) and the config
    as text, written by tensorboard's own event writer and summary functions. The event
    file's name carries the run hash; `.shepherd-<hash>.done` beside it marks it whole."""

    def __init__(self, root: Path):
        self.root = Path(root)
        self.where = str(self.root)

    def spec(self) -> dict:
        return {"backend": "tensorboard", "dir": self.where}

    def _folder(self, run: RunInfo) -> Path:
        return self.root / run.composition / f"seed={run.seed}"

    def _done(self, run: RunInfo) -> Path:
        return self._folder(run) / f".shepherd-{run.digest}.done"

    def logged(self, run: RunInfo) -> bool:
        return self._done(run).is_file()

    def open(self, run: RunInfo) -> _TensorBoardRun:
        """Start the run's event file, replacing what an earlier try or a redone run left."""
        folder = self._folder(run)
        folder.mkdir(parents=True, exist_ok=True)
        for path in [*folder.glob("events.out.tfevents.*.shepherd-*"), *folder.glob(".shepherd-*")]:
            path.unlink(missing_ok=True)
        return _TensorBoardRun(folder, run, self._done(run))


class _TensorBoardRun:
    def __init__(self, folder: Path, run: RunInfo, done: Path):
        from tensorboard.compat.proto.event_pb2 import Event
        from tensorboard.plugins.hparams.summary_v2 import hparams_pb
        from tensorboard.plugins.text.summary_v2 import text_pb
        from tensorboard.summary.writer.event_file_writer import EventFileWriter

        self.done, self.Event = done, Event
        self.writer = EventFileWriter(
            str(folder), flush_secs=FLUSH_SECONDS, filename_suffix=f".shepherd-{run.digest}"
        )
        now = time.time()
        hparams = {
            k: v if isinstance(v, (bool, int, float, str)) else _text(v)
            for k, v in run.params.items()
            if v is not None
        }
        text = "\n".join(f"    {k}: {_text(v)}" for k, v in run.params.items())  # markdown code
        self._write(hparams_pb(hparams, trial_id=run.name, start_time_secs=now), 0, now)
        self._write(text_pb("config", text), 0, now)

    def _write(self, summary, step: int, wall: float) -> None:
        self.writer.add_event(self.Event(wall_time=wall, step=step, summary=summary))

    def log(self, step: int, values: dict, wall: float) -> None:
        from tensorboard.compat.proto.summary_pb2 import Summary
        from tensorboard.plugins.scalar.summary_v2 import scalar_pb

        parts = [scalar_pb(tag, value).value[0] for tag, value in values.items()]
        self._write(Summary(value=parts), step, wall)

    def close(self, ok: bool) -> None:
        """End the hparams session (success or failure) and flush; mark a whole run."""
        from tensorboard.plugins.hparams import api_pb2, metadata, plugin_data_pb2
        from tensorboard.plugins.hparams.summary_v2 import _summary_pb

        # summary.session_end_pb builds the same through TensorFlow; summary_v2's builder not
        now = time.time()
        status = api_pb2.STATUS_SUCCESS if ok else api_pb2.STATUS_FAILURE
        end = plugin_data_pb2.SessionEndInfo(status=status, end_time_secs=now)
        data = plugin_data_pb2.HParamsPluginData(session_end_info=end)
        self._write(_summary_pb(metadata.SESSION_END_INFO_TAG, data), 0, now)
        self.writer.close()
        if ok:
            write_text(self.done, "")


class MlflowSink:
    """One MLflow run (named `<composition>/seed=<s>`) per run, in experiment `experiment`:
    its config as params, what ran it as tags (`mlflow.source.git.commit`,
    `shepherd.command`, `shepherd.hash`), its points as metric histories, status RUNNING
    until it ends. A run is found again by its tag shepherd.hash and status FINISHED."""

    def __init__(self, uri: str, experiment: str, artifacts: str | None = None):
        self.where, self.experiment, self.artifacts = uri, experiment, artifacts
        self._client, self._id = None, None

    def spec(self) -> dict:
        return {
            "backend": "mlflow",
            "uri": self.where,
            "experiment": self.experiment,
            "artifacts": self.artifacts,
        }

    def _ready(self):
        if self._client is None:
            from mlflow.tracking import MlflowClient

            with quiet_store():
                client = MlflowClient(tracking_uri=self.where)
                found = client.get_experiment_by_name(self.experiment)
            if found:
                self._id = found.experiment_id
            else:
                self._id = client.create_experiment(
                    self.experiment, artifact_location=self.artifacts
                )
            self._client = client
        return self._client

    def _runs(self, run: RunInfo):
        return self._ready().search_runs(
            [self._id], filter_string=f"tags.`shepherd.hash` = '{run.digest}'"
        )

    def logged(self, run: RunInfo) -> bool:
        return any(r.info.status == "FINISHED" for r in self._runs(run))

    def open(self, run: RunInfo) -> _MlflowRun:
        """Start the run, deleting what an earlier try of it left unfinished."""
        client = self._ready()
        for stale in self._runs(run):
            if stale.info.status != "FINISHED":
                client.delete_run(stale.info.run_id)
        return _MlflowRun(client, self._id, run)

    def log_report(self, report: Path) -> str:
        """The experiment's report folder (report.html, figures, summary.csv) as the
        artifacts of its run `report` (tag shepherd.report), replaced when rewritten."""
        from mlflow.entities import RunStatus

        client = self._ready()
        found = client.search_runs([self._id], filter_string="tags.`shepherd.report` = 'true'")
        if found:
            run_id = found[0].info.run_id
            client.update_run(run_id, status=RunStatus.to_string(RunStatus.RUNNING))
        else:
            made = client.create_run(self._id, run_name="report", tags={"shepherd.report": "true"})
            run_id = made.info.run_id
        client.log_artifacts(run_id, str(report))
        client.set_terminated(run_id, "FINISHED")
        return run_id


class _MlflowRun:
    def __init__(self, client, experiment_id: str, run: RunInfo):
        from mlflow.entities import Param

        self.client = client
        tags = {
            **run.tags,
            "shepherd.hash": run.digest,
            "shepherd.composition": run.composition,
            "shepherd.seed": str(run.seed),
        }
        self.id = client.create_run(experiment_id, run_name=run.name, tags=tags).info.run_id
        params = [Param(k, _text(v)[:6000]) for k, v in run.params.items()]
        for i in range(0, len(params), 100):
            client.log_batch(self.id, params=params[i : i + 100])
        self.pending, self.sent = [], time.monotonic()

    def log(self, step: int, values: dict, wall: float) -> None:
        from mlflow.entities import Metric

        stamp = int(wall * 1000)
        self.pending += [Metric(tag, value, stamp, step) for tag, value in values.items()]
        if time.monotonic() - self.sent >= FLUSH_SECONDS:
            self.flush()

    def flush(self) -> None:
        for i in range(0, len(self.pending), MLFLOW_BATCH):
            self.client.log_batch(self.id, metrics=self.pending[i : i + MLFLOW_BATCH])
        self.pending, self.sent = [], time.monotonic()

    def close(self, ok: bool) -> None:
        try:
            self.flush()
        finally:
            self.client.set_terminated(self.id, "FINISHED" if ok else "FAILED")


@contextlib.contextmanager
def quiet_store():
    """MLflow's store set-up without its INFO lines (`Creating initial MLflow database
    tables...`, alembic's migrations): the console is shepherd's."""
    names = ("mlflow", "mlflow.store.db.utils", "alembic", "alembic.runtime.migration")
    loggers = [logging.getLogger(name) for name in names]
    levels = [logger.level for logger in loggers]
    for logger in loggers:
        logger.setLevel(logging.WARNING)
    try:
        yield
    finally:
        for logger, level in zip(loggers, levels):
            logger.setLevel(level)


TIMEOUT_KEYS = ("MLFLOW_HTTP_REQUEST_TIMEOUT", "MLFLOW_HTTP_REQUEST_MAX_RETRIES")


def mlflow_limits() -> None:
    """Bound a tracking server's requests (MLflow waits 120 s on each and retries it 7
    times by default), so an unreachable URI costs seconds: MLFLOW_HTTP_REQUEST_TIMEOUT
    and _MAX_RETRIES, unless set already. The environment carries them to the workers."""
    for key, value in zip(TIMEOUT_KEYS, (MLFLOW_TIMEOUT, MLFLOW_RETRIES)):
        os.environ.setdefault(key, str(value))


@contextlib.contextmanager
def probe_limits():
    """Shorter limits for the first request, unless the user set their own."""
    old = {key: os.environ.get(key) for key in TIMEOUT_KEYS}
    if old[TIMEOUT_KEYS[0]] is None or old[TIMEOUT_KEYS[0]] == str(MLFLOW_TIMEOUT):
        os.environ.update(zip(TIMEOUT_KEYS, (str(PROBE_TIMEOUT), "0")))
    try:
        yield
    finally:
        for key, value in old.items():
            if value is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = value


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


def _columns(trace, i: int) -> dict:
    return {
        "reward": trace.reward[:, i],
        "green": trace.green[:, i],
        "red": trace.red[:, i],
        "reset": trace.reset[:, i],
    }


def stored_columns(path: Path) -> dict:
    """A steps file's tracked columns, each (T,)."""
    table = pq.read_table(path, columns=list(SCALARS.values()))
    return {name: table.column(name).to_numpy() for name in SCALARS.values()}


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
