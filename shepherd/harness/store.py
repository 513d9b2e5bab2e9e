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

# The store's parts, one job each: store_layout (schemas, names, atomic writes), store_write,
# store_verify, store_scan, store_diff, store_read. This module keeps the names callers use.
from shepherd.harness.store_diff import config_difference, flat, seed_list
from shepherd.harness.store_layout import (
    EVENTS_FILE,
    EVENTS_SCHEMA,
    GOAL_COLUMNS,
    GOAL_SCHEMA,
    OLD_NAMES,
    PARTITIONS,
    RUN_META,
    SCHEMA,
    STEPS_FILE,
    TEMP_MARK,
    StoreError,
    check_name,
    read_experiment,
    read_json,
    run_dir,
    write_json,
    write_text,
)
from shepherd.harness.store_read import check_one_config, config_groups, read_results, stray_note
from shepherd.harness.store_scan import (
    Scan,
    StoredRun,
    dataset_around,
    folder_experiment,
    foreign,
    parse_run_folder,
    scan,
    scan_folder,
    strays,
)
from shepherd.harness.store_verify import Unfinished, check_steps_file, read_sidecar, verify_run
from shepherd.harness.store_write import (
    events_table,
    is_goal_task,
    sha256_of,
    steps_table,
    write_run,
)

__all__ = [
    "EVENTS_FILE",
    "EVENTS_SCHEMA",
    "GOAL_COLUMNS",
    "GOAL_SCHEMA",
    "OLD_NAMES",
    "PARTITIONS",
    "RUN_META",
    "SCHEMA",
    "STEPS_FILE",
    "TEMP_MARK",
    "Scan",
    "StoreError",
    "StoredRun",
    "Unfinished",
    "check_name",
    "check_one_config",
    "check_steps_file",
    "config_difference",
    "config_groups",
    "dataset_around",
    "events_table",
    "flat",
    "folder_experiment",
    "foreign",
    "is_goal_task",
    "parse_run_folder",
    "read_experiment",
    "read_json",
    "read_results",
    "read_sidecar",
    "run_dir",
    "scan",
    "scan_folder",
    "seed_list",
    "sha256_of",
    "steps_table",
    "stray_note",
    "strays",
    "verify_run",
    "write_json",
    "write_run",
    "write_text",
]
