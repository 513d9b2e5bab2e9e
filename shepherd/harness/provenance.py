"""What ran a sweep and on what: the command, Hydra's overrides, the machine, the code's
git state and the package versions (recorded in experiment.json and every _run.json)."""

from __future__ import annotations

import os
import platform
import socket
import subprocess
import sys
from datetime import datetime, timezone
from importlib import metadata
from pathlib import Path

from shepherd import __version__

#: Distributions recorded only when installed: looked up by their metadata, never imported
#: (importing torch costs seconds).
OPTIONAL = ("torch", "stable-baselines3", "ray")


def _git(where: Path, *args: str) -> str | None:
    """`git <args>` in `where`, its stdout; None outside a git checkout (an installed
    wheel) or without git."""
    try:
        done = subprocess.run(["git", *args], capture_output=True, text=True, cwd=where, timeout=5)
    except (OSError, subprocess.SubprocessError):
        return None
    return done.stdout if done.returncode == 0 else None


def git_state(where: Path = Path(__file__).parent) -> tuple[str | None, bool | None]:
    """(commit, dirty) of the repository holding `where` (by default the package's): dirty
    when `git status --porcelain` lists anything; (None, None) outside a git checkout."""
    commit = (_git(where, "rev-parse", "HEAD") or "").strip() or None
    if commit is None:
        return None, None
    status = _git(where, "status", "--porcelain")
    return commit, None if status is None else bool(status.strip())


def _version(distribution: str) -> str | None:
    try:
        return metadata.version(distribution)
    except metadata.PackageNotFoundError:
        return None


def environment() -> dict:
    """Package versions and the git commit and dirty flag, recorded in every _run.json; the
    optional deep and Ray packages only when installed."""
    import numpy
    import pyarrow

    from shepherd.agents.fast import kernels

    commit, dirty = git_state()
    found = {
        "shepherd": __version__,
        "python": platform.python_version(),
        "numpy": numpy.__version__,
        "pyarrow": pyarrow.__version__,
        "numba": None if kernels.numba is None else kernels.numba.__version__,
        "pandas": _version("pandas"),
        "hydra-core": _version("hydra-core"),
        "gymnasium": _version("gymnasium"),
        "git_commit": commit,
        "git_dirty": dirty,
    }
    for name in OPTIONAL:
        if _version(name) is not None:
            found[name] = _version(name)
    return found


def _hydra() -> dict:
    """Hydra's overrides, group choices and multirun job of the running app; {} outside
    one (a Python caller of run_sweep)."""
    try:
        from hydra.core.hydra_config import HydraConfig
    except ImportError:
        return {}
    if not HydraConfig.initialized():
        return {}
    hydra = HydraConfig.get()
    found = {
        "overrides": [str(o) for o in hydra.overrides.task],
        # the groups picked (agent=shepherd, ...); not Hydra's own, nor the preset loads
        "choices": {
            str(k): str(v)
            for k, v in hydra.runtime.choices.items()
            if v is not None and not str(k).startswith("hydra/") and "@presets." not in str(k)
        },
    }
    if hydra.mode is not None and hydra.mode.name == "MULTIRUN":
        found["job"] = {"num": int(hydra.job.num), "sweep_dir": str(hydra.sweep.dir)}
    return found


def invocation() -> dict:
    """How this process was started: its command line, Hydra's overrides (None outside
    Hydra), group choices and multirun job, the folder, the UTC start time, the host and
    its cores (all and those this process may use)."""
    try:
        usable = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):  # not on every OS
        usable = None
    return {
        "argv": list(sys.argv),
        "overrides": None,
        **_hydra(),
        "cwd": os.getcwd(),
        "started": datetime.now(timezone.utc).isoformat(timespec="seconds"),
        "host": socket.gethostname(),
        "cores": os.cpu_count(),
        "usable_cores": usable,
    }
