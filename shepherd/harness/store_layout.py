"""The results folder's layout (store.py): its Parquet schemas and file names, StoreError,
run folders' paths, atomic writes, experiment.json."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pyarrow as pa

from shepherd.checks import safe_name

#: The per-step schema of steps.parquet.
SCHEMA = pa.schema(
    [
        ("step", pa.int64()),
        ("reward", pa.float32()),
        ("green", pa.int8()),
        ("red", pa.int8()),
        ("reset", pa.bool_()),
    ]
)


#: The columns a goal task's steps.parquet adds (PointMaze, `shepherd.env.goal.vector`): success,
#: whether the point is within the goal's radius after the step (the env's
#: info["success"]). There `green` counts goals reached and `red` stays 0, and `reset`
#: marks the step that ended an episode.
GOAL_COLUMNS = pa.schema([("success", pa.bool_())])


#: Every column a steps file may hold: WaterWorld runs have SCHEMA's, goal tasks these.
GOAL_SCHEMA = pa.schema(list(SCHEMA) + list(GOAL_COLUMNS))


#: _events.parquet, beside steps.parquet in a run with events (shepherd/lifelong/events.py):
#: one row per event, in the order applied; `detail` is the event as written, as JSON
EVENTS_SCHEMA = pa.schema(
    [
        ("step", pa.int64()),
        ("scope", pa.string()),
        ("change", pa.string()),
        ("label", pa.string()),
        ("detail", pa.string()),
    ]
)


PARTITIONS = pa.schema([("agent", pa.string()), ("seed", pa.int64())])


STEPS_FILE = "steps.parquet"


RUN_META = "_run.json"  # the run's record: config, hash, versions, sha256s, status


EVENTS_FILE = "_events.parquet"  # EVENTS_SCHEMA's rows, in a run with events


#: The sidecars' names before runs/ was one dataset; read when the new one is absent.
OLD_NAMES = {RUN_META: "run.json", EVENTS_FILE: "events.parquet"}


TEMP_MARK = ".tmp-"  # in the names of the hidden temp files writers rename into place


class StoreError(ValueError):
    """A results folder or file that cannot be used; the message names it."""


def check_name(what: str, name) -> str:
    """`name` if it is a safe folder name (`shepherd.checks.NAME_PATTERN`: composition names
    become folders agent=<name>), else StoreError naming `what`."""
    try:
        return safe_name(what, name)
    except ValueError as err:
        raise StoreError(str(err)) from None


def run_dir(out: Path, agent: str, seed: int) -> Path:
    """<out>/runs/agent=<agent>/seed=<seed>, refused (StoreError) unless `agent` is a safe
    name and the folder resolves inside <out>/runs."""
    check_name("composition name", agent)
    runs = Path(out) / "runs"
    directory = runs / f"agent={agent}" / f"seed={int(seed)}"
    if not directory.resolve().is_relative_to(runs.resolve()):  # e.g. agent= a symlink out
        raise StoreError(f"{directory} resolves outside {runs}")
    return directory


def _atomic(path: Path, write) -> None:
    """Call write(temp_path), then rename the temp file onto `path`."""
    path.parent.mkdir(parents=True, exist_ok=True)
    temp = path.with_name(f".{path.name}{TEMP_MARK}{os.getpid()}")
    try:
        write(temp)
        with open(temp, "rb") as handle:
            os.fsync(handle.fileno())
        os.replace(temp, path)
    finally:
        if temp.exists():
            temp.unlink()


def write_text(path: Path, text: str) -> None:
    _atomic(Path(path), lambda p: p.write_text(text))


def write_json(path: Path, data: dict) -> None:
    _atomic(Path(path), lambda p: p.write_text(json.dumps(data, indent=1, sort_keys=True)))


def read_json(path: Path) -> dict | None:
    """The JSON at path, or None if it is missing or not a JSON object."""
    try:
        data = json.loads(Path(path).read_text())
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) else None


def read_experiment(out: Path) -> dict | None:
    """<out>/experiment.json, None if absent; StoreError naming it if it is damaged."""
    path = Path(out) / "experiment.json"
    if not path.exists():
        return None
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError) as err:
        raise StoreError(f"{path} is damaged (not JSON: {err})") from None
    if not isinstance(data, dict):
        raise StoreError(f"{path} is damaged: {type(data).__name__}, not a JSON object")
    for key in ("config", "identity"):
        if key in data and not isinstance(data[key], dict):
            raise StoreError(
                f"{path} is damaged: its {key} is {type(data[key]).__name__}, not a mapping"
            )
    return data
