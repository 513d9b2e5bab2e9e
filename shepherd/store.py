"""The results store: one Parquet schema, atomic writes, and reading a results folder.

Layout: <out>/experiment.json, and per run <out>/runs/agent=<name>/seed=<s>/steps.parquet
with run.json beside it. A run is finished exactly when its run.json says status "done";
run.json is written after steps.parquet, and both by rename from a hidden temp file, so a
run killed at any moment leaves nothing a reader takes as finished.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

#: The per-step schema of steps.parquet.
SCHEMA = pa.schema([
    ("step", pa.int64()),
    ("reward", pa.float32()),
    ("green", pa.int8()),
    ("red", pa.int8()),
    ("reset", pa.bool_()),
])
PARTITIONS = pa.schema([("agent", pa.string()), ("seed", pa.int64())])


class StoreError(ValueError):
    """A results folder or file that cannot be used; the message names it."""


def run_dir(out: Path, agent: str, seed: int) -> Path:
    return Path(out) / "runs" / f"agent={agent}" / f"seed={seed}"


def _atomic(path: Path, write) -> None:
    """Call write(temp_path), then rename the temp file onto `path`."""
    path.parent.mkdir(parents=True, exist_ok=True)
    temp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    try:
        write(temp)
        with open(temp, "rb") as handle:
            os.fsync(handle.fileno())
        os.replace(temp, path)
    finally:
        if temp.exists():
            temp.unlink()


def write_json(path: Path, data: dict) -> None:
    _atomic(Path(path), lambda p: p.write_text(json.dumps(data, indent=1, sort_keys=True)))


def read_json(path: Path) -> dict | None:
    """The JSON at path, or None if it is missing or not a JSON object."""
    try:
        data = json.loads(Path(path).read_text())
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) else None


def steps_table(reward, green, red, reset) -> pa.Table:
    """(T,) arrays of one run -> the steps table (step counts from 0)."""
    return pa.table({
        "step": np.arange(len(reward), dtype=np.int64),
        "reward": np.asarray(reward, np.float32),
        "green": np.asarray(green, np.int8),
        "red": np.asarray(red, np.int8),
        "reset": np.asarray(reset, bool),
    }, schema=SCHEMA)


def write_run(out: Path, agent: str, seed: int, table: pa.Table, meta: dict) -> Path:
    """Write one finished run: steps.parquet, then run.json with status "done"."""
    directory = run_dir(out, agent, seed)
    _atomic(directory / "steps.parquet",
            lambda p: pq.write_table(table, p, compression="zstd", write_statistics=True))
    write_json(directory / "run.json", {**meta, "status": "done", "agent": agent, "seed": seed})
    return directory


def run_status(out: Path, agent: str, seed: int) -> dict | None:
    """The run.json of a finished run, else None."""
    directory = run_dir(out, agent, seed)
    meta = read_json(directory / "run.json")
    if meta is None or meta.get("status") != "done" or not (directory / "steps.parquet").exists():
        return None
    return meta


def finished_runs(out: Path) -> list[dict]:
    """run.json of every finished run under out/runs."""
    found = []
    for meta_path in sorted((Path(out) / "runs").glob("agent=*/seed=*/run.json")):
        meta = read_json(meta_path)
        if meta and meta.get("status") == "done" and (meta_path.parent / "steps.parquet").exists():
            found.append(meta)
    return found


def check_steps_file(path: Path) -> None:
    """Raise StoreError naming `path` unless it is a Parquet file with the steps schema."""
    try:
        schema = pq.read_schema(path)
    except Exception as err:  # pyarrow raises several types for foreign or broken files
        raise StoreError(f"{path}: not a readable Parquet file ({err})") from None
    missing = [f.name for f in SCHEMA if f.name not in schema.names]
    if missing:
        raise StoreError(f"{path}: missing column(s) {missing}; a steps file has "
                         f"{SCHEMA.names}")
    wrong = [f"{f.name} is {schema.field(f.name).type}, expected {f.type}"
             for f in SCHEMA if schema.field(f.name).type != f.type]
    if wrong:
        raise StoreError(f"{path}: wrong column type(s): {'; '.join(wrong)}")


def read_results(out: Path, columns: list[str] | None = None):
    """All finished runs of a results folder as one tidy DataFrame.

    Args:
        out: the results folder.
        columns: the step columns to read (default: all); `agent` and `seed` always come.

    Returns:
        a pandas DataFrame with columns agent, seed and the requested ones.
    """
    import pyarrow.dataset as ds

    out = Path(out)
    if not (out / "runs").is_dir():
        raise StoreError(f"{out}: no runs/ folder here; is it a shepherd results folder?")
    files = [str(run_dir(out, m["agent"], m["seed"]) / "steps.parquet") for m in finished_runs(out)]
    if not files:
        raise StoreError(f"{out}: no finished runs")
    wanted = list(SCHEMA.names) if columns is None else list(columns)
    unknown = [c for c in wanted if c not in SCHEMA.names]
    if unknown:
        raise StoreError(f"unknown column(s) {unknown}; the steps columns are {SCHEMA.names}")
    dataset = ds.dataset(files, schema=pa.schema(list(SCHEMA) + list(PARTITIONS)), format="parquet",
                         partitioning=ds.partitioning(PARTITIONS, flavor="hive"),
                         partition_base_dir=str(out / "runs"))
    table = dataset.to_table(columns=["agent", "seed"] + wanted)
    return table.to_pandas()
