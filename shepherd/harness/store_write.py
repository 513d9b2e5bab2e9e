"""Writing a run (store.py): its steps table, its events, steps.parquet then _run.json,
each by rename."""

from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from shepherd.harness.store_layout import (
    EVENTS_FILE,
    EVENTS_SCHEMA,
    GOAL_SCHEMA,
    OLD_NAMES,
    RUN_META,
    SCHEMA,
    STEPS_FILE,
    _atomic,
    run_dir,
    write_json,
)


def steps_table(reward, green, red, reset, success=None) -> pa.Table:
    """(T,) arrays of one run -> the steps table (step counts from 0): SCHEMA's columns, and
    GOAL_SCHEMA's with `success` (a goal task's)."""
    columns = {
        "step": np.arange(len(reward), dtype=np.int64),
        "reward": np.asarray(reward, np.float32),
        "green": np.asarray(green, np.int8),
        "red": np.asarray(red, np.int8),
        "reset": np.asarray(reset, bool),
    }
    if success is None:
        return pa.table(columns, schema=SCHEMA)
    return pa.table({**columns, "success": np.asarray(success, bool)}, schema=GOAL_SCHEMA)


def is_goal_task(env) -> bool:
    """Whether an env config (a run's config["env"]) is a goal task's, whose steps files
    have GOAL_SCHEMA's columns."""
    from shepherd.env.goal.vector import GOAL_ENVS

    return isinstance(env, dict) and env.get("name") in GOAL_ENVS


def sha256_of(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def events_table(events: list) -> pa.Table:
    """A run's events (`shepherd.lifelong.events.Event`s, in order) -> its events table."""
    columns = {
        "step": [e.step for e in events],
        "scope": [e.scope for e in events],
        "change": [e.what for e in events],
        "label": [e.label for e in events],
        "detail": [e.detail() for e in events],
    }
    return pa.table(columns, schema=EVENTS_SCHEMA)


def _write_parquet(path: Path, table: pa.Table) -> None:
    _atomic(path, lambda p: pq.write_table(table, p, compression="zstd", write_statistics=True))


def write_run(
    out: Path, agent: str, seed: int, table: pa.Table, meta: dict, events: pa.Table | None = None
) -> Path:
    """Write one finished run: steps.parquet (and _events.parquet, for a run with events),
    then _run.json with status "done" and the files' sha256 and the row count.

    The sidecars of a run this one replaces go first, under both names, so the folder
    reads as unfinished until the new _run.json lands and never holds an old record.
    """
    directory = run_dir(out, agent, seed)
    for name in (RUN_META, EVENTS_FILE):
        (directory / name).unlink(missing_ok=True)
        (directory / OLD_NAMES[name]).unlink(missing_ok=True)
    path = directory / STEPS_FILE
    _write_parquet(path, table)
    done = {"status": "done", "agent": agent, "seed": seed, "steps_sha256": sha256_of(path)}
    if events is not None:
        _write_parquet(directory / EVENTS_FILE, events)
        done["events_sha256"] = sha256_of(directory / EVENTS_FILE)
    write_json(directory / RUN_META, {**meta, **done, "steps_rows": table.num_rows})
    return directory
