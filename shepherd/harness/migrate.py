"""Re-hash a results folder's runs of the kinds whose specs now hold only the keys they read
(random, greedy, monolithic: `shepherd.harness.kinds.KINDS`), so a sweep of the same
config finds them done instead of refusing them as another config's.

Their computation did not change, only their record: run.json's `config.agent` loses the
keys the kind never read and `hash` is recomputed from what is left. A run is rewritten
only if it is in the old layout and its hash is the one its config gives, each run.json
by rename from a temp file (`store.write_json`), under the folder's lock.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from shepherd.harness.identity import run_hash
from shepherd.harness.kinds import spec_of
from shepherd.harness.lock import folder_lock
from shepherd.harness.store import StoreError, scan, write_json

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
    """What a migration did: run folders rewritten, already migrated, and refused (why)."""

    migrated: list[str] = field(default_factory=list)
    current: list[str] = field(default_factory=list)
    refused: list[tuple[str, str]] = field(default_factory=list)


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
    """Re-hash the finished runs of MOVED_KINDS in `out`; idempotent.

    Runs of other kinds are left alone, as are damaged ones (the next sweep redoes them).
    A run of a moved kind is refused, and left as it is, if its spec is in neither layout
    or its stored hash is not the one its config gives (another version's game, or an
    edited run.json). Raises StoreError if `out` is not a results folder, FolderBusy if a
    sweep or report holds it.
    """
    out = Path(out)
    if not (out / "runs").is_dir():
        raise StoreError(f"{out}: not a shepherd results folder (no runs/)")
    done = Migration()
    with folder_lock(out, "shepherd-migrate"):
        for run in scan(out).runs:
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
                        "game differs for this seed, or its run.json was edited)"
                    )
                digest = run_hash(env, new, steps, run.seed)
            except (ValueError, TypeError, KeyError) as err:
                done.refused.append((where, str(err) or type(err).__name__))
                continue
            config = {**run.config, "agent": new}
            write_json(run.directory / "run.json", {**run.meta, "config": config, "hash": digest})
            done.migrated.append(where)
    return done
