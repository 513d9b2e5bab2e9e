"""A results folder's runs (store.py): each run folder verified, foreign runs and strays
named with the reason they are left out."""

from __future__ import annotations

import os
import re
from dataclasses import dataclass, field
from pathlib import Path

from shepherd.checks import COMPOSITION_RULE, NAME_PATTERN, reads_back
from shepherd.harness.identity import config_identity, game_identity
from shepherd.harness.store_diff import config_difference
from shepherd.harness.store_layout import (
    OLD_NAMES,
    STEPS_FILE,
    StoreError,
    read_experiment,
)
from shepherd.harness.store_verify import Unfinished, verify_run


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
