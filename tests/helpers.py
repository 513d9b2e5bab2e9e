"""Helpers several test modules share: a composed and checked config, quiet progress,
a results folder's step logs, shepherd-run in a subprocess."""

import os
import subprocess
import sys
from pathlib import Path

import shepherd.cli.run  # noqa: F401  (registers the schemas)
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf
from shepherd.cli.run import experiment_sweepers, installed
from shepherd.conf import CONF_DIR, experiment_choices, multi_args

from shepherd.harness.checks import check

CONF = str(CONF_DIR)
#: Hydra's Optuna sweeper (the tune extra): the shipped searches pick it in their defaults,
#: so they compose only where it is installed
HAVE_OPTUNA = installed("hydra_plugins.hydra_optuna_sweeper")


def is_search(name: str) -> bool:
    """Whether conf/experiment/<name>.yaml picks a sweeper plugin (a search/tune_*)."""
    return bool(experiment_sweepers(name))


def shipped_experiments() -> list[str]:
    """conf/experiment/**/*.yaml's choices (maze/maze_umaze); the searches only where their
    plugin is installed."""
    names = sorted(experiment_choices())
    return [n for n in names if HAVE_OPTUNA or not is_search(n)]


def composed(*overrides) -> dict:
    """The resolved config of `shepherd-run <overrides>`, not checked."""
    with initialize_config_dir(config_dir=CONF, version_base="1.3"):
        cfg = compose(config_name="config", overrides=list(overrides))
    return OmegaConf.to_container(cfg, resolve=True)


def config(*overrides) -> dict:
    return check(composed(*overrides))


def small(*overrides) -> dict:
    return config("steps=1200", "seeds=3", *overrides)


def quiet(*args, **kwargs):
    pass


def files_of(out: Path) -> dict:
    return {
        str(p.relative_to(out)): p.read_bytes() for p in sorted(out.glob("runs/*/*/steps.parquet"))
    }


def shepherd_run(*args, cwd, **kwargs) -> subprocess.CompletedProcess:
    """`shepherd-run *args` in a subprocess from `cwd`, headless, output captured."""
    env = {**os.environ, "SDL_VIDEODRIVER": "dummy"}
    return subprocess.run(
        [sys.executable, "-m", "shepherd.cli.run", *args],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
        **kwargs,
    )


def tuned_multi() -> dict:
    """conf/agent/multi_3_7_23.yaml as `MultiShepherd.of`'s keyword arguments (all but
    its kind and resolutions), so agent tests build the tuned agent the preset ships."""
    return multi_args("multi_3_7_23")
