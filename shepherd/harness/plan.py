"""An experiment against its results folder: the runs to do, in batches, and what is done.

Every finished run of a composition name must have one config, whichever seeds were
asked for: a folder holding another config under a planned name is refused, or with
overwrite=true that config's runs are removed. Damaged runs are listed and redone.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path

from shepherd.harness.compose import compositions
from shepherd.harness.identity import config_identity, fingerprint, game_identity, run_hash
from shepherd.harness.kinds import KINDS
from shepherd.harness.migrate import stale_hint
from shepherd.harness.schema import ConfigError
from shepherd.harness.store import (
    Scan,
    StoreError,
    config_difference,
    read_experiment,
    scan,
    seed_list,
)

Q_BYTES_PER_BATCH = 4 * 2**30  # cap a batch's Q-values at this many bytes
TRACE_BYTES_PER_STEP = 7  # a run's step log in memory: reward f32, green, red i8, reset


@dataclass
class Plan:
    """What a sweep will do to its folder.

    batches: dicts {spec, env, steps, seeds, hashes}, one composition's seeds each.
    done: names (agent=<n>/seed=<s>) of the runs already finished with this config.
    redo: (path, why) of damaged run folders this sweep rewrites.
    remove: run folders of another config under a planned name (overwrite=true).
    wipe: overwrite=true on a folder of another experiment: its runs/ goes.
    """

    batches: list[dict] = field(default_factory=list)
    done: list[str] = field(default_factory=list)
    redo: list[tuple[str, str]] = field(default_factory=list)
    remove: list[Path] = field(default_factory=list)
    wipe: bool = False

    @property
    def runs(self) -> list[tuple[str, int, str]]:
        """(agent, seed, hash) of every run to do."""
        return [
            (b["spec"]["name"], s, h) for b in self.batches for s, h in zip(b["seeds"], b["hashes"])
        ]


def experiment_identity(cfg: dict) -> dict:
    """What makes two sweeps the same experiment. Seeds and compositions may differ: more
    of either extends the experiment, and every run's config is checked on its own."""
    return {
        "experiment": cfg["experiment"]["name"],
        "env": game_identity(cfg["env"]),
        "steps": cfg["steps"],
    }


def _same_experiment(previous: dict, identity: dict) -> bool:
    """Whether experiment.json's identity is this one (written before compositions left
    the identity, it lists them: they are compared run by run instead)."""
    stored = dict(previous.get("identity") or {})
    stored.pop("compositions", None)
    return fingerprint(stored) == fingerprint(identity)


def _previous(cfg: dict, out: Path) -> bool:
    """Whether the folder must be wiped (overwrite=true on another experiment's folder);
    ConfigError without overwrite."""
    try:
        previous = read_experiment(out)
    except StoreError as err:
        if cfg["overwrite"]:
            return True
        raise ConfigError(
            f"{err}; pass overwrite=true to start {out} afresh, or choose another out="
        ) from None
    if previous is None or _same_experiment(previous, experiment_identity(cfg)):
        return False
    if not cfg["overwrite"]:
        raise ConfigError(
            f"{out} holds results of a different experiment (experiment.json's name, game "
            "or steps differ); pass overwrite=true to replace them, or choose another out="
        )
    return True


def plan(cfg: dict, out: Path) -> Plan:
    """The runs still to do, as batches, and what stays, is redone or goes.

    Raises ConfigError if `out` holds results of another config (unless overwrite).
    """
    out = Path(out)
    result = Plan(wipe=_previous(cfg, out))
    found = Scan() if result.wipe else scan(out, cfg["steps"])
    todo: dict[str, tuple[dict, list]] = {}
    seeds = range(cfg["first_seed"], cfg["first_seed"] + cfg["seeds"])
    for spec in compositions(cfg):
        name = spec["name"]
        want = config_identity({"env": cfg["env"], "agent": spec, "steps": cfg["steps"]})
        foreign = [r for r in found.of(name) if r.identity != want]
        if foreign and not cfg["overwrite"]:
            raise ConfigError(
                f"{out}/runs/agent={name} holds {len(foreign)} run(s) of another config "
                f"(seeds {seed_list(r.seed for r in foreign)}; "
                f"{config_difference(foreign[0].identity, want)}, stored vs asked): one "
                "name, one config. Pass overwrite=true to replace them, or give this "
                "composition another name (agent.name=...) or out="
                + stale_hint(foreign[0].config, out)
            )
        result.remove += [r.directory for r in foreign]
        kept = {r.seed: r for r in found.of(name) if r.identity == want}
        for seed in seeds:
            digest = run_hash(cfg["env"], spec, cfg["steps"], seed)
            stored = kept.get(seed)
            if stored is not None and stored.meta.get("hash") == digest:
                result.done.append(f"agent={name}/seed={seed}")
                continue
            if stored is not None and not cfg["overwrite"]:
                raise ConfigError(
                    f"{stored.directory} holds a run of this config with another run hash "
                    f"({stored.meta.get('hash')}, now {digest}): it was computed by a "
                    "version of shepherd whose game differs for this seed; pass "
                    "overwrite=true to recompute it"
                )
            todo.setdefault(name, (spec, []))[1].append((seed, digest))
    planned = {f"agent={n}/seed={s}" for n, (_, runs) in todo.items() for s, _ in runs}
    result.redo = [
        (p, why)
        for p, why in found.damaged
        if Path(p).relative_to(out / "runs").as_posix() in planned
    ]
    result.batches = batches_of(cfg, list(todo.values()))
    return result


def batches_of(cfg: dict, todo: list[tuple[dict, list]]) -> list[dict]:
    """Split each composition's runs into batches that fit in memory `workers` at a time."""
    dims = cfg["env"].get("dims", 2)
    workers = cfg["workers"] or os.cpu_count() or 1
    memory = machine_memory()
    brake = bool(cfg["env"].get("brake"))  # a sixth action for every composition
    for spec, _ in todo:
        check_run_fits(sized(spec, brake), dims, cfg["steps"], memory)
    per_worker = max(1, math.ceil(workers / max(1, len(todo))))
    batches = []
    for spec, runs in todo:
        size = cfg["batch_size"] or math.ceil(len(runs) / per_worker)
        cap = _batch_cap(sized(spec, brake), dims, cfg["steps"], workers, memory)
        size = max(1, min(size, cap))
        for start in range(0, len(runs), size):
            chunk = runs[start : start + size]
            batches.append(
                {
                    "spec": spec,
                    "experiment": cfg["experiment"]["name"],
                    "env": cfg["env"],
                    "steps": cfg["steps"],
                    "seeds": [s for s, _ in chunk],
                    "hashes": [h for _, h in chunk],
                }
            )
    if cfg["backend"] == "local":
        check_concurrent_fit(batches, min(workers, len(batches)), dims, memory, brake)
    return batches


def sized(spec: dict, brake: bool) -> dict:
    """The spec as its memory is counted: with the experiment's brake action (env.brake)
    as its own (agent.brake), which adds an action to every table."""
    return {**spec, "brake": True} if brake and KINDS[spec["kind"]].q_bytes else spec


def q_bytes_per_run(spec: dict, dims: int = 2) -> int:
    """The float32 Q-values one run of the composition holds at most, by its kind's
    registry entry (0 for kinds that count none)."""
    count = KINDS[spec["kind"]].q_bytes
    return count(spec, dims) if count else 0


def run_bytes(spec: dict, dims: int, steps: int) -> int:
    """What one run holds in memory while it steps: Q-values and its step log."""
    return q_bytes_per_run(spec, dims) + TRACE_BYTES_PER_STEP * steps


def machine_memory() -> int | None:
    """Physical memory in bytes, None where the platform does not say."""
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):
        return None


def _batch_cap(spec: dict, dims: int, steps: int, workers: int, memory: int | None) -> int:
    if KINDS[spec["kind"]].build is None:  # deep: trained one by one, a run per batch is
        return 1  # written when done and times itself (wall_seconds)
    budget = Q_BYTES_PER_BATCH if memory is None else min(Q_BYTES_PER_BATCH, memory // workers)
    return max(1, min(1024, budget // run_bytes(spec, dims, steps)))


def _gib(n: int) -> str:
    return f"{n / 2**30:.1f} GiB"


def check_run_fits(spec: dict, dims: int, steps: int, memory: int | None) -> None:
    """Refuse, before any run starts, a composition one run of which cannot fit in memory."""
    if memory is None:
        return
    q, log = q_bytes_per_run(spec, dims), TRACE_BYTES_PER_STEP * steps
    if q > memory:
        raise ConfigError(
            f"composition {spec['name']}: one run's Q-values need {_gib(q)}, more than "
            f"this machine's {_gib(memory)} (its resolutions, their agent.tilings and the "
            "Shepherds its agent.events add); use agent.shared=true or fewer "
            "agent.velocity_bins, or lower resolutions or fewer tilings"
        )
    if q + log > memory:
        raise ConfigError(
            f"composition {spec['name']}: one run's step log of steps={steps:,} needs "
            f"{_gib(log)} ({TRACE_BYTES_PER_STEP} bytes a step) beside {_gib(q)} of "
            f"Q-values, more than this machine's {_gib(memory)}; use fewer steps"
        )


def check_concurrent_fit(
    batches: list[dict], workers: int, dims: int, memory: int | None, brake: bool = False
) -> None:
    """Refuse a sweep whose `workers` largest batches, running at once, exceed memory."""
    if memory is None or not batches:
        return
    sizes = sorted(
        (
            (len(b["seeds"]) * run_bytes(sized(b["spec"], brake), dims, b["steps"]), b)
            for b in batches
        ),
        key=lambda x: -x[0],
    )[:workers]
    need = sum(size for size, _ in sizes)
    if need > memory:
        biggest = sizes[0][1]
        per_run = run_bytes(sized(biggest["spec"], brake), dims, biggest["steps"])
        fit = max(1, memory // per_run)
        raise ConfigError(
            f"the {len(sizes)} batches that run at once (workers={workers}) need "
            f"{_gib(need)}, more than this machine's {_gib(memory)}: composition "
            f"{biggest['spec']['name']} needs {_gib(per_run)} a run; use workers={fit} "
            "or fewer (and batch_size=1)"
        )
