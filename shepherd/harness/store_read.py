"""Reading a results folder into one table (store.py): the finished runs only, one config
a composition, what was left out and why in `attrs`."""

from __future__ import annotations

import warnings
from pathlib import Path

import pyarrow as pa

from shepherd.harness.store_diff import config_difference, seed_list
from shepherd.harness.store_layout import GOAL_SCHEMA, OLD_NAMES, PARTITIONS, SCHEMA, StoreError
from shepherd.harness.store_scan import Scan, StoredRun, scan_folder
from shepherd.harness.store_write import is_goal_task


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
