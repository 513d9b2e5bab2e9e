"""The TensorBoard sink (tracking.py): one event file per run under `tracking.dir`."""

from __future__ import annotations

import time
from pathlib import Path

from shepherd.harness.store import (
    write_text,
)
from shepherd.harness.tracking_shared import (
    FLUSH_SECONDS,
    RunInfo,
    _text,
)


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
