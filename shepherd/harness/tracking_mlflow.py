"""The MLflow sink (tracking.py): one MLflow run per run, its store, its HTTP limits."""

from __future__ import annotations

import contextlib
import logging
import os
import re
import time
from pathlib import Path

from shepherd.harness.tracking_shared import (
    FLUSH_SECONDS,
    RunInfo,
    _text,
)

MLFLOW_BATCH = 1000  # MLflow's most metrics in one log_batch call (100 params)


MLFLOW_TIMEOUT = 10  # seconds per HTTP request to a tracking server, and one retry


MLFLOW_RETRIES = 1


PROBE_TIMEOUT = 5  # the first request, before any batch: no retry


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
