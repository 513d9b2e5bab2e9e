"""The results store: one Parquet schema, atomic writes, verified finished runs, reading a folder.

Layout: <out>/experiment.json, and per run <out>/runs/agent=<name>/seed=<s>/steps.parquet
with _run.json beside it (and _events.parquet, for a run with events). steps.parquet is
written first, then _run.json, each by rename from a hidden temp file; _run.json records
the sha256 and row count of its steps.parquet. A run is finished exactly when `verify_run`
accepts it: the sweep (what to skip), the reader (`read_results`) and the report share that
one definition, so they never disagree. A run's agent and seed are those of its folder
names, so a copied folder is not counted twice, and every finished run of one composition
name must have one config.

The sidecars' names start with `_` so that <out>/runs reads as one hive-partitioned
dataset (agent, seed and the step columns) with every tool's plain one-liner: Arrow, pandas,
Spark and Hive skip files whose names start with `_` or `.`, and DuckDB and polars read the
glob runs/*/*/steps.parquet. Those readers do not verify: they also read a run folder the
shepherd reader leaves out, and fail on any other file a user puts under runs/ (`scan`
lists those as `strays`). Folders written before were named run.json and events.parquet
(OLD_NAMES): each is read under its new name or, if absent, its old one (so a sweep resumes
in an old folder), and `shepherd-migrate` renames them.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from shepherd.checks import COMPOSITION_RULE, NAME_PATTERN, reads_back, safe_name
from shepherd.harness.identity import config_identity, game_identity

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


@dataclass
class StoredRun:
    """A verified finished run: its agent and seed (from the folder names) and _run.json."""

    agent: str
    seed: int
    directory: Path
    meta: dict = field(repr=False)

    @property
    def path(self) -> Path:
        return self.directory / STEPS_FILE

    @property
    def config(self) -> dict:
        return self.meta["config"]

    @property
    def identity(self) -> dict:
        """What the run computes, seed aside (`shepherd.harness.identity.config_identity`)."""
        return config_identity(self.config)


@dataclass
class Scan:
    """A results folder read once: its finished runs, and what was left out and why."""

    runs: list[StoredRun] = field(default_factory=list)
    left_out: list[tuple[str, str]] = field(default_factory=list)  # (path, why)
    damaged: list[tuple[str, str]] = field(default_factory=list)  # left out, not unfinished
    strays: list[tuple[str, str]] = field(default_factory=list)  # (path, why): see `strays`

    def of(self, agent: str) -> list[StoredRun]:
        return [r for r in self.runs if r.agent == agent]


def parse_run_folder(directory: Path) -> tuple[str, int] | None:
    """(agent, seed) of a folder runs/agent=<name>/seed=<s> with a safe name and a seed
    written as `str(int)` (so seed=07 cannot pose as seed=7), else None."""
    agent, seed = directory.parent.name, directory.name
    if not (agent.startswith("agent=") and seed.startswith("seed=")):
        return None
    agent, seed = agent[len("agent=") :], seed[len("seed=") :]
    if not re.fullmatch(NAME_PATTERN, agent) or not re.fullmatch(r"0|[1-9][0-9]{0,18}", seed):
        return None
    return agent, int(seed)


def folder_experiment(out: Path) -> dict | None:
    """What every run of <out> must share, from its experiment.json (None without one):
    the experiment's name, its game (`game_identity`) and run length. StoreError if
    experiment.json is damaged."""
    config = (read_experiment(out) or {}).get("config")
    if not isinstance(config, dict):
        return None
    experiment = config.get("experiment") or {}
    env = config.get("env")
    return {  # what it does not say (a record written by hand, say) is not judged
        "experiment": experiment.get("name") if isinstance(experiment, dict) else None,
        "env": game_identity(env) if isinstance(env, dict) and env else None,
        "steps": config.get("steps"),
    }


def foreign(meta: dict, folder: dict | None) -> str | None:
    """Why the finished run of record `meta` does not belong in a folder whose experiment
    is `folder` (`folder_experiment`): another game or another experiment, e.g. a run
    folder copied in from elsewhere; None if it belongs (or the folder says nothing)."""
    if folder is None:
        return None
    env = game_identity(meta["config"].get("env") or {})
    if folder["env"] is not None and env != folder["env"]:
        differs = config_difference({"env": env}, {"env": folder["env"]})
        return (
            f"a run of another game than the folder's experiment ({differs}; run vs "
            "experiment.json): copied from another results folder?"
        )
    name = meta.get("experiment")
    if name is not None and folder["experiment"] is not None and name != folder["experiment"]:
        return (
            f"a run of experiment {name!r} in the folder of experiment "
            f"{folder['experiment']!r}: copied from another results folder?"
        )
    return None


def scan_folder(out: Path) -> Scan:
    """`scan` of a results folder as its readers see it: runs of the folder's run length,
    and runs of another game or experiment than experiment.json's left out, with why."""
    folder = folder_experiment(out)
    return scan(out, None if folder is None else folder["steps"], folder)


def scan(out: Path, steps: int | None = None, folder: dict | None = None) -> Scan:
    """Verify every run folder under <out>/runs (an absent folder scans as empty); `steps`,
    if given, is the run length every run must have, and `folder` (`folder_experiment`) the
    experiment each must belong to (the sweep does not pass it: it refuses a foreign run
    under a name it plans, rather than redo it)."""
    found = Scan()
    runs = Path(out) / "runs"
    if not runs.is_dir():
        return found
    for directory in sorted(p for p in runs.glob("*/*") if not p.name.startswith(".")):
        if directory.parent.name.startswith(".") or not directory.is_dir():
            continue
        names = parse_run_folder(directory)
        if names is None:
            found.left_out.append(
                (str(directory), "not a run folder: expected agent=<name>/seed=<integer>")
            )
            found.damaged.append(found.left_out[-1])
            continue
        try:
            meta = verify_run(directory, *names, steps=steps)
        except StoreError as err:  # named by its folder; the reason names the file
            why = str(err).replace(f"{directory}/", "").removeprefix(f"{directory}: ")
            found.left_out.append((str(directory), why))
            if not isinstance(err, Unfinished):
                found.damaged.append(found.left_out[-1])
            continue
        why = foreign(meta, folder)
        if why is not None:
            found.left_out.append((str(directory), why))
            continue
        found.runs.append(StoredRun(*names, directory, meta))
    found.strays = strays(out)
    return found


def dataset_around(path: Path) -> Path | None:
    """The runs/ of a results folder (one with experiment.json) that `path` is or lies in,
    resolved, else None: whatever is written there joins that folder's dataset."""
    path = Path(path).resolve()
    for folder in (path, *path.parents):
        if folder.name == "runs" and (folder.parent / "experiment.json").is_file():
            return folder
    return None


def strays(out: Path) -> list[tuple[str, str]]:
    """(path, why) of the files under <out>/runs that stop it reading as one dataset: any
    file but a run folder's steps.parquet whose path has no part starting with `_` or `.`
    (which Arrow and pandas skip). Old sidecars (OLD_NAMES) are named as such."""
    runs, found = Path(out) / "runs", []
    old = set(OLD_NAMES.values())
    for root, dirs, files in os.walk(runs):
        dirs[:] = sorted(d for d in dirs if not d.startswith(("_", ".")))
        for name in sorted(f for f in files if not f.startswith(("_", "."))):
            path = Path(root) / name
            in_run = Path(root).parent.parent == runs and parse_run_folder(Path(root))
            if in_run and name == STEPS_FILE and not reads_back(in_run[0]):
                why = f"{Path(root).parent.name}: {COMPOSITION_RULE}; rename the folder"
                found.append((str(path), why))
                continue
            if in_run and name == STEPS_FILE:
                continue
            if in_run and name in old:
                new = next(k for k, v in OLD_NAMES.items() if v == name)
                why = f"the old name of {new}: `shepherd-migrate {out}` renames it"
            else:
                why = (
                    "not a run's steps file: reading runs/ as one dataset (pandas, pyarrow) "
                    "fails on it or adds its rows; move it out of runs/ or start its name with _"
                )
            found.append((str(path), why))
    return found


def flat(data: dict, prefix: str = "") -> dict:
    """Nested mappings as one level of dotted keys: {"a": {"b": 1}} -> {"a.b": 1}."""
    out = {}
    for key, value in data.items():
        if isinstance(value, dict) and value:
            out.update(flat(value, f"{prefix}{key}."))
        else:
            out[f"{prefix}{key}"] = value
    return out


def config_difference(a: dict, b: dict) -> str:
    """The keys in which two run configs differ, as `key: a vs b; ...`."""
    fa, fb = flat(a), flat(b)
    keys = sorted(k for k in set(fa) | set(fb) if fa.get(k, "<unset>") != fb.get(k, "<unset>"))
    return "; ".join(f"{k}: {fa.get(k, '<unset>')!r} vs {fb.get(k, '<unset>')!r}" for k in keys)


def seed_list(seeds) -> str:
    """[0, 1, 2, 5] -> "0-2, 5"."""
    seeds, parts = sorted(seeds), []
    for s in seeds:
        if parts and s == parts[-1][1] + 1:
            parts[-1][1] = s
        else:
            parts.append([s, s])
    return ", ".join(str(a) if a == b else f"{a}-{b}" for a, b in parts)


def config_groups(runs: list[StoredRun]) -> list[tuple[dict, list[int]]]:
    """The distinct configs (identities) among `runs` (one composition's), each with its
    seeds, the most common first."""
    groups: list[tuple[dict, list[int]]] = []
    for run in runs:
        for identity, seeds in groups:
            if identity == run.identity:
                seeds.append(run.seed)
                break
        else:
            groups.append((run.identity, [run.seed]))
    return sorted(groups, key=lambda g: -len(g[1]))


def check_one_config(found: Scan, out: Path) -> None:
    """StoreError naming the composition and the differing keys if any composition name
    holds finished runs of two configs (they must never be pooled)."""
    for agent in sorted({r.agent for r in found.runs}):
        groups = config_groups(found.of(agent))
        if len(groups) > 1:
            (a, seeds_a), (b, seeds_b) = groups[:2]
            raise StoreError(
                f"{out}/runs/agent={agent} holds runs of {len(groups)} configs under one name "
                f"(seeds {seed_list(seeds_a)} vs {seed_list(seeds_b)} differ in "
                f"{config_difference(a, b)}); rerun one config with overwrite=true, or move "
                "the other's run folders out"
            )


def read_results(out: Path, columns: list[str] | None = None):
    """All finished runs of a results folder as one tidy DataFrame.

    Args:
        out: the results folder.
        columns: the step columns to read (default: all); `agent` and `seed` always come.

    Returns:
        a pandas DataFrame with columns agent, seed and the requested ones; `attrs["left_out"]`
        lists (path, why) of the run folders that are not finished runs, as the report does,
        and `attrs["strays"]` the files that stop other tools reading runs/ (`strays`),
        also named in a warning.

    Raises:
        StoreError: not a results folder, no finished run, or two configs under one name.
    """
    import pyarrow.dataset as ds

    out = Path(out)
    if not (out / "runs").is_dir():
        raise StoreError(f"{out}: no runs/ folder here; is it a shepherd results folder?")
    found = scan_folder(out)
    if not found.runs:
        raise StoreError(
            f"{out}: no finished runs"
            + "".join(f"; {path}: {why}" for path, why in found.left_out[:5])
        )
    check_one_config(found, out)
    # a goal task's runs all have its columns (one config per name, one env per folder)
    schema = GOAL_SCHEMA if all(is_goal_task(r.config.get("env")) for r in found.runs) else SCHEMA
    wanted = list(schema.names) if columns is None else list(columns)
    unknown = [c for c in wanted if c not in schema.names]
    if unknown:
        raise StoreError(f"unknown column(s) {unknown}; the steps columns are {schema.names}")
    dataset = ds.dataset(
        [str(r.path) for r in found.runs],
        schema=pa.schema(list(schema) + list(PARTITIONS)),
        format="parquet",
        partitioning=ds.partitioning(PARTITIONS, flavor="hive"),
        partition_base_dir=str(out / "runs"),
    )
    frame = dataset.to_table(columns=["agent", "seed"] + wanted).to_pandas()
    frame.attrs["left_out"] = found.left_out
    frame.attrs["strays"] = found.strays
    if found.strays:
        warnings.warn(stray_note(out, found.strays), stacklevel=2)
    return frame


def stray_note(out: Path, found: list[tuple[str, str]]) -> str:
    """One line on `strays(out)`: how many, the first few, and what to do."""
    old = [p for p in found if Path(p[0]).name in OLD_NAMES.values()]
    other = [p for p, _ in found if Path(p).name not in OLD_NAMES.values()]
    parts = []
    if old:
        parts.append(
            f"{len(old)} old-named sidecar(s) (e.g. {old[0][0]}), which `shepherd-migrate "
            f"{out}` renames"
        )
    if other:
        more = ", ..." if len(other) > 3 else ""
        parts.append(
            f"{', '.join(other[:3])}{more}: no run's steps file (move it out of runs/ or start "
            "its name with _)"
        )
    return (
        f"{len(found)} file(s) under {Path(out) / 'runs'} stop other tools reading it as one "
        f"dataset: {'; '.join(parts)}"
    )
