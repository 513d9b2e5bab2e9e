"""Helpers several test modules share: a composed and checked config, quiet progress,
a results folder's step logs, the commands in this process (their refusals) and in a
subprocess (their exit paths)."""

import contextlib
import copy
import functools
import importlib
import io
import os
import signal
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest
import shepherd.cli.run  # noqa: F401  (registers the schemas)
from hydra import compose, initialize_config_dir
from hydra._internal.config_loader_impl import ConfigLoaderImpl
from hydra.core.override_parser.overrides_parser import OverridesParser
from omegaconf import DictConfig, OmegaConf
from shepherd.cli.run import JobError, experiment_sweepers, installed, run
from shepherd.conf import CONF_DIR, experiment_choices, multi_args

from shepherd.harness.checks import check

CONF = str(CONF_DIR)
#: Hydra's Optuna sweeper (the tune extra): the shipped searches pick it in their defaults,
#: so they compose only where it is installed
HAVE_OPTUNA = installed("hydra_plugins.hydra_optuna_sweeper")


#: the tests that compose every shipped config: one worker runs them all (pyproject's
#: --dist=loadgroup), each config composed once there
EVERY_CONFIG = pytest.mark.xdist_group("every_config")


def is_search(name: str) -> bool:
    """Whether conf/experiment/<name>.yaml picks a sweeper plugin (a search/tune_*)."""
    return bool(experiment_sweepers(name))


def search_config(experiment: str) -> DictConfig:
    """conf/config.yaml with `experiment=<experiment>`, Hydra's own keys included (the
    sweeper's storage, study name and search space), uncached: a bare compose."""
    with initialize_config_dir(config_dir=CONF, version_base="1.3"):
        return compose(
            config_name="config", overrides=[f"experiment={experiment}"], return_hydra_config=True
        )


def shipped_experiments() -> list[str]:
    """conf/experiment/**/*.yaml's choices (maze/maze_umaze); the searches only where their
    plugin is installed."""
    names = sorted(experiment_choices())
    return [n for n in names if HAVE_OPTUNA or not is_search(n)]


def composed(*overrides) -> dict:
    """The resolved config of `shepherd-run <overrides>`, not checked: a fresh copy of the
    first composition of these overrides (Hydra takes most of a second a compose)."""
    return copy.deepcopy(_composed(overrides))


@functools.cache
def _composed(overrides: tuple) -> dict:
    choices, values = split_overrides(overrides)
    if values is None:  # a package or hydra override: Hydra composes it whole
        cfg = _compose(overrides)
    else:
        cfg = copy.deepcopy(_compose(choices))
        ConfigLoaderImpl._apply_overrides_to_config(values, cfg)
    return OmegaConf.to_container(cfg, resolve=True)


@functools.cache
def _compose(overrides: tuple) -> DictConfig:
    with initialize_config_dir(config_dir=CONF, version_base="1.3"):
        return compose(config_name="config", overrides=list(overrides))


#: conf/'s config groups (experiment, agent, env, ...; agent/tuned, hydra/help): an override
#: of one picks a file, which changes the defaults list
GROUPS = {str(p.relative_to(CONF_DIR)) for p in CONF_DIR.rglob("*") if p.is_dir()}


def split_overrides(overrides: tuple) -> tuple[tuple, list | None]:
    """(the overrides that pick a group's option, the parsed value overrides), as Hydra
    splits them (hydra.core.override_parser; config_loader_impl applies the value ones to
    the composed config last, in order): the composition of the first, cached, then the
    second applied to a copy of it is Hydra's composition of all of them, at a fraction of
    the cost. None for the values when an override names a package or hydra's config."""
    parsed = OverridesParser.create().parse_overrides(list(overrides))
    choices, values = [], []
    for line, override in zip(overrides, parsed):
        key = override.key_or_group
        if override.package is not None or key.startswith("hydra"):
            return overrides, None
        (choices if key in GROUPS else values).append((line, override))
    picked = [line for line, _ in choices]
    groups = [override.key_or_group for _, override in choices]
    plain = not any(o.is_add() or o.is_force_add() or o.is_delete() for _, o in choices)
    if plain and len(set(groups)) == len(groups):  # one pick per group: the defaults list,
        picked.sort()  # not the line, orders them, so any order is one cached composition
    return tuple(picked), [override for _, override in values]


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


@contextlib.contextmanager
def working_dir(path: Path | None):
    """`path` as the working directory for the block (contextlib.chdir is Python 3.11's)."""
    before = os.getcwd()
    os.chdir(path or before)
    try:
        yield
    finally:
        os.chdir(before)


def refused(*overrides, cwd: Path) -> str:
    """The error `shepherd-run <overrides>` exits 2 with, from `cwd`, in this process: the
    composed config through the command's own `run` (the checks, the objective's, the
    folder's lock and plan), with no Hydra app and no subprocess. Fails if it runs, or
    errs in another way."""
    with working_dir(cwd), pytest.raises(JobError) as caught:
        run(composed(*overrides))
    assert caught.value.code == 2, caught.value
    return str(caught.value)


@dataclass
class Ran:
    """A command run in this process: its exit status and what it printed."""

    returncode: int
    stdout: str
    stderr: str


def in_process(command: str, *args, cwd: Path | None = None) -> Ran:
    """`shepherd-<command> *args` (report, migrate, watch: a `main(argv)` that returns the
    exit status) in this process from `cwd`, its output captured; argparse's own exits give
    their status. An exception that leaves main fails the test (a traceback, in a shell)."""
    main = importlib.import_module(f"shepherd.cli.{command}").main
    out, err = io.StringIO(), io.StringIO()
    with working_dir(cwd):
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                code = main([str(a) for a in args])
            except SystemExit as stop:
                code = stop.code
    return Ran(code, out.getvalue(), err.getvalue())


def _command(command: str, args) -> list[str]:
    return [sys.executable, "-m", f"shepherd.cli.{command}", *map(str, args)]


HEADLESS = {"SDL_VIDEODRIVER": "dummy", "SDL_AUDIODRIVER": "dummy"}


def shepherd(command: str, *args, cwd, timeout=300, **kwargs) -> subprocess.CompletedProcess:
    """`shepherd-<command> *args` (run, report, migrate, watch) in a subprocess from `cwd`,
    headless, output captured: for a command's exit paths (its refusals are tested in
    process, through `refused` and `in_process`)."""
    env = {**os.environ, **HEADLESS, **kwargs.pop("env", {})}
    return subprocess.run(
        _command(command, args),
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=timeout,
        **kwargs,
    )


def shepherd_run(*args, cwd, **kwargs) -> subprocess.CompletedProcess:
    """`shepherd-run *args` in a subprocess from `cwd`, headless, output captured."""
    return shepherd("run", *args, cwd=cwd, **kwargs)


def shepherd_start(*args, cwd, **kwargs) -> subprocess.Popen:
    """`shepherd-run *args` started from `cwd` in its own process group with Ctrl-C's default
    disposition (a shell starts background jobs with SIGINT ignored, and children inherit
    that), as a terminal runs it; stdout and stderr piped as text unless given."""
    env = {**os.environ, **HEADLESS, **kwargs.pop("env", {})}
    options = dict(stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) | kwargs
    return subprocess.Popen(
        _command("run", args),
        cwd=cwd,
        env=env,
        start_new_session=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
        **options,
    )


def tuned_multi() -> dict:
    """conf/agent/multi_3_7_23.yaml as `MultiShepherd.of`'s keyword arguments (all but
    its kind and resolutions), so agent tests build the tuned agent the preset ships."""
    return multi_args("multi_3_7_23")


def search_study(sweep: Path, name: str = "tune_shepherd"):
    """The Optuna study a search keeps in `<sweep>/study.db`, read afresh (a study object
    caches the trials its own process asked for)."""
    import optuna

    return optuna.load_study(study_name=name, storage=f"sqlite:///{sweep}/study.db")
