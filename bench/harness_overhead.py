"""Harness overhead: a 50,000-step run through `shepherd-run`'s machinery vs the bare loop.

Run: python bench/harness_overhead.py [--steps 50000]. Prints the bare run_batch time, the
same run through run_sweep in-process (planning, Parquet and JSON writes), the fixed cost
of the process pool (spawn start-up, imports, IPC, writes) measured on 1-step runs, both as
percentages of the bare run, and the wall time of the default quick experiment.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import shepherd.cli.run  # noqa: F401  (registers the schemas)
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf
from shepherd.conf import CONF_DIR

from shepherd.env.waterworld.rules import Rules
from shepherd.harness.checks import check
from shepherd.harness.compose import compositions
from shepherd.harness.factory import make_agent, make_env
from shepherd.harness.runner import run_batch
from shepherd.harness.sweep import run_sweep

CONF = str(CONF_DIR)


def config(*overrides) -> dict:
    with initialize_config_dir(config_dir=CONF, version_base="1.3"):
        return check(
            OmegaConf.to_container(compose("config", overrides=list(overrides)), resolve=True)
        )


def bare(cfg: dict, seeds) -> float:
    spec = compositions(cfg)[0]
    start = time.perf_counter()
    env = make_env(cfg["env"], len(seeds))
    agent = make_agent(spec, Rules(**{k: v for k, v in cfg["env"].items() if k != "name"}), seeds)
    run_batch(agent, env, seeds, cfg["steps"])
    return time.perf_counter() - start


def through_harness(cfg: dict) -> float:
    with tempfile.TemporaryDirectory() as out:
        start = time.perf_counter()
        outcome = run_sweep(cfg, Path(out), echo=lambda *a, **k: None)
        assert not outcome.failed, outcome.failed
        return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--steps", type=int, default=50_000)
    args = parser.parse_args()
    one = config("experiment=single", "seeds=1", f"steps={args.steps}", "workers=1")
    t_bare = bare(one, [0])
    t_harness = through_harness(one)
    print(
        f"one run, N7, {args.steps:,} steps: bare {t_bare:.2f} s, harness in-process "
        f"{t_harness:.2f} s, overhead {100 * (t_harness / t_bare - 1):+.1f}%"
    )
    # the pool's fixed cost: spawn two workers, import, run one step each, write, collect
    tiny = config("experiment=single", "seeds=2", "steps=1", "workers=2", "batch_size=1")
    t_pool = through_harness(tiny)
    print(
        f"process pool, two 1-step runs end to end (spawn, imports, IPC, writes): "
        f"{t_pool:.2f} s, paid once per sweep"
    )
    for runs in (2, 16, 400):
        print(
            f"  per run in a sweep of {runs:3d} runs: {t_pool / runs:.3f} s = "
            f"{100 * t_pool / runs / t_bare:.2f}% of a {args.steps:,}-step run"
        )
    with tempfile.TemporaryDirectory() as out:
        start = time.perf_counter()
        subprocess.run(
            [sys.executable, "-m", "shepherd.cli.run", f"out={out}"],
            check=True,
            capture_output=True,
        )
        print(
            f"quick experiment (shepherd-run, defaults): {time.perf_counter() - start:.1f} s wall"
        )


if __name__ == "__main__":
    main()
