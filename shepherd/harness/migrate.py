"""Bring a results folder up to the current store: rename its runs' old sidecars
(run.json, events.parquet -> _run.json, _events.parquet: `shepherd.harness.store`), so runs/
reads as one dataset, and re-hash its runs of the kinds whose specs now hold only the keys
they read (random, greedy, monolithic: `shepherd.harness.kinds.KINDS`), so a sweep of the
same config finds them done instead of refusing them as another config's.

Each rename is one os.replace, the events file's before the record's, so a kill leaves
every run readable (each sidecar is read under its new name, else its old one) and the next
migration finishes the job. The re-hashed runs' computation did not change, only their
record: _run.json's `config.agent` loses the keys the kind never read and `hash` is
recomputed from what is left. A run is rewritten only if it is in the old layout and its
hash is the one its config gives, each _run.json by rename from a temp file
(`store.write_json`). All of it under the folder's lock.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

from shepherd.harness.identity import run_hash
from shepherd.harness.kinds import spec_of
from shepherd.harness.lock import folder_lock
from shepherd.harness.store import (
    OLD_NAMES,
    RUN_META,
    StoreError,
    parse_run_folder,
    read_experiment,
    scan,
    write_json,
)

MOVED_KINDS = ("random", "greedy", "monolithic")

# The old rule, kept here only: every kind but dqn and ppo recorded every agent key but
# the deep ones, and the last three only when set (velocity_edges, red_weights null;
# red_scale fixed). Spelled out, not derived, so later keys cannot change what it reads.
OLD_KEYS = (
    "kind",
    "name",
    "resolutions",
    "priorities",
    "mode",
    "tolerance",
    "alpha",
    "gamma",
    "epsilon",
    "target",
    "q_init",
    "green_weight",
    "red_weight",
    "offset_resolution",
    "gain",
    "velocity_bins",
    "velocity_scale",
    "shared",
)
OLD_OPTIONAL = ("velocity_edges", "red_weights", "red_scale")


@dataclass
class Migration:
    """What a migration did: run folders whose sidecars it renamed, runs re-hashed, already
    current, and refused (why); the stray files left under runs/ (`store.strays`); and
    what is damaged and left as it is (why): experiment.json, and run folders whose record
    or files do not read (`store.scan`'s damaged, which a sweep redoes)."""

    renamed: list[str] = field(default_factory=list)
    migrated: list[str] = field(default_factory=list)
    current: list[str] = field(default_factory=list)
    refused: list[tuple[str, str]] = field(default_factory=list)
    strays: list[tuple[str, str]] = field(default_factory=list)
    damaged: list[tuple[str, str]] = field(default_factory=list)


def rename_sidecars(directory: Path) -> bool:
    """Rename a run folder's old sidecars to their new names (events first, the record
    last); whether it renamed any. Idempotent. StoreError, before renaming that file, if
    one is there under both names with different bytes (the reader takes the new one)."""
    renamed = False
    for new in sorted(OLD_NAMES, key=lambda n: n == RUN_META):  # the record last
        old, target = directory / OLD_NAMES[new], directory / new
        if not old.exists():
            continue
        if target.exists():
            if old.read_bytes() != target.read_bytes():
                raise StoreError(
                    f"holds both {old.name} and {new} (the reader reads {new}); move out "
                    f"the stale one, or rerun the run with overwrite=true"
                )
            old.unlink()  # the same file twice: a copy the new name already has
        else:
            os.replace(old, target)
        renamed = True
    return renamed


def _old_layout(spec: dict) -> bool:
    keys = set(spec)
    return set(OLD_KEYS) <= keys <= set(OLD_KEYS) | set(OLD_OPTIONAL)


def stale_hint(stored: dict, out: Path) -> str:
    """A pointer to shepherd-migrate if `stored` (a run's config) is of a moved kind and in
    the old layout, else "" (for the planner's "another config" refusal)."""
    spec = stored.get("agent")
    if isinstance(spec, dict) and spec.get("kind") in MOVED_KINDS and _old_layout(spec):
        return (
            f" They were written before {', '.join(MOVED_KINDS)} runs recorded only their "
            f"own keys: `shepherd-migrate {out}` re-hashes them in place."
        )
    return ""


def migrate(out: Path) -> Migration:
    """Rename the old sidecars of every run folder in `out`, then re-hash the finished runs
    of MOVED_KINDS; idempotent.

    Runs of other kinds are only renamed, damaged ones too (the next sweep redoes them).
    A run of a moved kind is refused, and left as it is, if its spec is in neither layout
    or its stored hash is not the one its config gives (another version's game, or an
    edited _run.json). Raises StoreError if `out` is not a results folder, FolderBusy if a
    sweep or report holds it.
    """
    out = Path(out)
    if not (out / "runs").is_dir():
        raise StoreError(f"{out}: not a shepherd results folder (no runs/)")
    done = Migration()
    with folder_lock(out, "shepherd-migrate"):
        for directory in sorted((out / "runs").glob("*/*")):
            if not directory.is_dir() or parse_run_folder(directory) is None:
                continue
            try:
                if rename_sidecars(directory):
                    done.renamed.append(str(directory))
            except (StoreError, OSError) as err:
                done.refused.append((str(directory), str(err)))
        found = scan(out)
        refused = {where for where, _ in done.refused}
        done.strays = [(p, why) for p, why in found.strays if str(Path(p).parent) not in refused]
        try:
            read_experiment(out)
        except StoreError as err:
            path = out / "experiment.json"
            why = str(err).removeprefix(f"{path} is ").removeprefix(f"{path}: ")
            done.damaged.append(
                (
                    str(path),
                    f"{why}; left as it is (shepherd-run refuses the folder until it "
                    "is repaired; overwrite=true starts it afresh)",
                )
            )
        done.damaged += [
            (p, f"{why}; left as it is (shepherd-run redoes the run)")
            for p, why in found.damaged
            if p not in refused
        ]
        for run in found.runs:
            spec = run.config.get("agent")
            if not isinstance(spec, dict) or spec.get("kind") not in MOVED_KINDS:
                continue
            where = str(run.directory)
            env, steps = run.config.get("env") or {}, run.config.get("steps")
            try:
                new = spec_of(spec)
                if spec == new:
                    if run.meta.get("hash") != run_hash(env, new, steps, run.seed):
                        raise ValueError("its hash is not the one its config gives")
                    done.current.append(where)
                    continue
                if not _old_layout(spec):
                    raise ValueError(f"its agent keys {sorted(spec)} are not shepherd's old layout")
                if run.meta.get("hash") != run_hash(env, spec, steps, run.seed):
                    raise ValueError(
                        "its hash is not the one its config gives (made by a version whose "
                        "game differs for this seed, or its record was edited)"
                    )
                digest = run_hash(env, new, steps, run.seed)
            except (ValueError, TypeError, KeyError) as err:
                done.refused.append((where, str(err) or type(err).__name__))
                continue
            config = {**run.config, "agent": new}
            write_json(run.directory / RUN_META, {**run.meta, "config": config, "hash": digest})
            done.migrated.append(where)
    return done
