"""What both trackers share (tracking.py): the tags and the stored columns they log, a
run's name, params and tags, and the windows a point sums."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq

from shepherd.harness.store import (
    flat,
)

#: Each tag's stored column (a point sums its window); charts/ the reward, counts/ catches
SCALARS = {
    "charts/reward": "reward",
    "counts/greens": "green",
    "counts/reds": "red",
    "counts/resets": "reset",
}


CUMULATIVE = "charts/cumulative_reward"  # the sum of all steps so far


TAGS = (*SCALARS, CUMULATIVE)


FLUSH_SECONDS = 5.0  # a live run reaches the tracker at least this often


def _text(value) -> str:
    return value if isinstance(value, str) else json.dumps(value, sort_keys=True)


def _first_line(err: Exception) -> str:
    text = str(err).strip()
    return f"{type(err).__name__}: {text.splitlines()[0]}" if text else type(err).__name__


@dataclass
class RunInfo:
    """One run as the trackers name it: `name` is `<composition>/seed=<s>`; `params` its
    config flattened (composition, seed, steps, hash, agent.*, env.*); `tags` what ran it
    (git commit, command)."""

    composition: str
    seed: int
    digest: str
    steps: int
    params: dict
    tags: dict = field(default_factory=dict)

    @property
    def name(self) -> str:
        return f"{self.composition}/seed={self.seed}"


def run_info(config: dict, composition: str, seed: int, digest: str, tags: dict) -> RunInfo:
    """A RunInfo from a run's config ({"env", "agent", "steps"}, as _run.json holds it)."""
    params = {
        "composition": composition,
        "seed": seed,
        "steps": config.get("steps"),
        "hash": digest,
        **flat({"agent": config.get("agent") or {}, "env": config.get("env") or {}}),
    }
    return RunInfo(composition, seed, str(digest), int(config.get("steps") or 0), params, tags)


def batch_runs(batch: dict, tags: dict) -> list[RunInfo]:
    """The RunInfo of each run of a planned batch (`Plan.batches`)."""
    spec = batch["spec"]
    config = {"env": batch["env"], "agent": spec, "steps": batch["steps"]}
    return [
        run_info(config, spec["name"], seed, digest, tags)
        for seed, digest in zip(batch["seeds"], batch["hashes"])
    ]


def source_tags(versions: dict | None, invocation: dict | None) -> dict:
    """What ran a run, as MLflow's source tags: the git commit (mlflow.source.git.commit),
    the command (shepherd.command: `shepherd-run` and its Hydra overrides)."""
    tags = {"mlflow.source.name": "shepherd-run", "mlflow.source.type": "LOCAL"}
    versions, invocation = versions or {}, invocation or {}
    if versions.get("git_commit"):
        tags["mlflow.source.git.commit"] = versions["git_commit"]
        tags["shepherd.git_dirty"] = str(versions.get("git_dirty"))
    overrides = invocation.get("overrides")
    if overrides is not None:
        tags["shepherd.command"] = " ".join(["shepherd-run", *overrides])
    elif invocation.get("argv"):
        tags["shepherd.command"] = " ".join(invocation["argv"])
    return tags


class Windows:
    """A run's points as its steps come in: windows of `every` steps (the last one may be
    shorter), each point the window's sums and the cumulative reward, at step = its end."""

    def __init__(self, steps: int, every: int):
        self.steps, self.every = steps, every
        self.start, self.total = 0, 0.0

    def points(self, columns: dict, done: int) -> list[tuple[int, dict]]:
        """The points of the windows that `done` recorded steps complete, not given yet.

        Args:
            columns: each stored column ("reward", "green", "red", "reset"), shape (>= done,).
            done: steps recorded so far (the run's length: every window).
        """
        found = []
        while self.start < self.steps:
            end = min(self.start + self.every, self.steps)
            if end > done:
                break
            values = {
                tag: float(np.asarray(columns[column][self.start : end], np.float64).sum())
                for tag, column in SCALARS.items()
            }
            self.total += values["charts/reward"]
            values[CUMULATIVE] = self.total
            found.append((end, values))
            self.start = end
        return found


def _columns(trace, i: int) -> dict:
    return {
        "reward": trace.reward[:, i],
        "green": trace.green[:, i],
        "red": trace.red[:, i],
        "reset": trace.reset[:, i],
    }


def stored_columns(path: Path) -> dict:
    """A steps file's tracked columns, each (T,)."""
    table = pq.read_table(path, columns=list(SCALARS.values()))
    return {name: table.column(name).to_numpy() for name in SCALARS.values()}
