"""Whether a run folder holds a finished run (store.py): `verify_run`, the one definition
the sweep, the reader and the report share."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import pyarrow.parquet as pq

from shepherd.harness.store_layout import (
    EVENTS_FILE,
    GOAL_SCHEMA,
    OLD_NAMES,
    RUN_META,
    SCHEMA,
    STEPS_FILE,
    StoreError,
)
from shepherd.harness.store_write import sha256_of


def read_sidecar(directory: Path, name: str) -> tuple[Path, bytes] | None:
    """(path, bytes) of a run's sidecar, read under its new name, else its old one; None if
    neither is there. Tried new, old, new: a rename by `shepherd-migrate` between two tries
    is never taken for a missing file. StoreError naming the file if it cannot be read."""
    directory = Path(directory)
    for path in (directory / name, directory / OLD_NAMES[name], directory / name):
        try:
            return path, path.read_bytes()
        except FileNotFoundError:
            continue
        except OSError as err:
            raise StoreError(f"{path}: cannot be read ({err.strerror})") from None
    return None


def check_steps_file(path: Path) -> int:
    """The row count of `path`; StoreError naming it unless it is a readable Parquet file
    with the steps schema."""
    try:
        schema = pq.read_schema(path)
        rows = pq.ParquetFile(path).metadata.num_rows
    except Exception as err:  # pyarrow raises several types for foreign or broken files
        raise StoreError(f"{path}: not a readable Parquet file ({err})") from None
    missing = [f.name for f in SCHEMA if f.name not in schema.names]
    if missing:
        raise StoreError(f"{path}: missing column(s) {missing}; a steps file has {SCHEMA.names}")
    wrong = [
        f"{f.name} is {schema.field(f.name).type}, expected {f.type}"
        for f in GOAL_SCHEMA  # a goal task's columns are checked where present
        if f.name in schema.names and schema.field(f.name).type != f.type
    ]
    if wrong:
        raise StoreError(f"{path}: wrong column type(s): {'; '.join(wrong)}")
    return rows


class Unfinished(StoreError):
    """A run folder whose run is not (yet) finished: redone, not reported as damaged."""


def verify_run(directory: Path, agent: str, seed: int, steps: int | None = None) -> dict:
    """_run.json of the finished run in `directory` (of `agent` and `seed`, from the folder
    names), checked against its steps.parquet; else Unfinished or StoreError saying why.

    Runs written before _run.json recorded a checksum are checked by schema and rows only.
    `steps`, if given, is the experiment's run length.
    """
    found, path = read_sidecar(directory, RUN_META), directory / STEPS_FILE
    if found is None:
        raise Unfinished(f"{directory}: no {RUN_META} (unfinished run)")
    meta_path, raw = found
    record = meta_path.name
    try:
        meta = json.loads(raw)
    except ValueError as err:
        raise StoreError(f"{meta_path}: not a JSON file ({err})") from None
    if not isinstance(meta, dict) or not isinstance(meta.get("config"), dict):
        raise StoreError(f"{meta_path}: not a {record} (no config mapping)")
    if meta.get("status") != "done":
        raise Unfinished(f"{meta_path}: status {meta.get('status')!r} (unfinished run)")
    if (meta.get("agent"), meta.get("seed")) != (agent, seed):
        raise StoreError(
            f"{meta_path}: a run of agent={meta.get('agent')} seed="
            f"{meta.get('seed')} in the folder of agent={agent} seed={seed} "
            "(a copied folder?)"
        )
    if not path.exists():
        raise StoreError(f"{path}: missing ({record} says done)")
    recorded = meta.get("steps_sha256")
    if recorded is not None and sha256_of(path) != recorded:
        raise StoreError(
            f"{path}: its sha256 is not the one {record} recorded (the file "
            "was changed, swapped or damaged after it was written)"
        )
    rows = check_steps_file(path)
    if meta.get("events_sha256") is not None:
        events = read_sidecar(directory, EVENTS_FILE)
        if events is None or hashlib.sha256(events[1]).hexdigest() != meta["events_sha256"]:
            where = directory / EVENTS_FILE if events is None else events[0]
            raise StoreError(
                f"{where}: missing, or not the file {record} recorded (changed or damaged "
                "after it was written)"
            )
    for want, what in (
        (meta.get("steps_rows"), f"{record} recorded"),
        (meta["config"].get("steps"), "the run's config has"),
        (steps, "the experiment's runs have"),
    ):
        if want is not None and rows != want:
            raise StoreError(f"{path}: {rows} rows where {what} {want} steps")
    return meta
