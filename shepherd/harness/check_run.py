"""The checks of a run's settings, outside the game and the agents: the seeds and budget,
the backend, tracking and progress, the results folder's places, the report's reach bars."""

from __future__ import annotations

import math
import re

from shepherd.checks import positive_number, share
from shepherd.harness.check_common import checked, one_of, positive
from shepherd.harness.schema import (
    BACKENDS,
    GOAL_ENV_NAMES,
    MAX_SEED,
    TRACKING_BACKENDS,
    ConfigError,
)


def check_counts(cfg: dict) -> None:
    """seeds, first_seed, steps, workers, batch_size; the last seed within MAX_SEED."""
    positive("seeds", cfg["seeds"])
    first = cfg["first_seed"]
    if isinstance(first, bool) or not isinstance(first, int) or first < 0:
        raise ConfigError(f"first_seed must be an integer >= 0, got {first!r}")
    last = first + cfg["seeds"] - 1
    if last > MAX_SEED:
        raise ConfigError(
            f"first_seed + seeds - 1 = {last} is past the largest seed "
            f"{MAX_SEED} (2**32 - 1: a run's seed seeds the game's numpy "
            f"RandomState, as PLE's rng=); got first_seed={first}, "
            f"seeds={cfg['seeds']}"
        )
    positive("steps", cfg["steps"])
    for key in ("workers", "batch_size"):
        if cfg[key] is not None:
            positive(key, cfg[key])


def check_backend(backend: str) -> None:
    """backend local or ray; ray needs Ray installed: refused here, before the folder and
    its lock are made, not when the sweep starts its batches."""
    import importlib.util

    one_of("backend", backend, BACKENDS)
    if backend == "ray" and importlib.util.find_spec("ray") is None:
        raise ConfigError("backend=ray needs Ray: python -m pip install 'shepherd-rl[ray]'")


#: The modules each tracking backend needs, and the extra that installs them
TRACKING_MODULES = {"tensorboard": ("tensorboard",), "mlflow": ("mlflow", "sqlalchemy", "alembic")}


def check_tracking(cfg: dict) -> None:
    """`tracking` (TrackingConfig) and `progress_every`; a backend whose package is not
    installed is refused here, before a run starts, not after the first batch."""
    import importlib.util

    tracking = cfg.get("tracking") or {}
    backend = one_of("tracking.backend", tracking.get("backend", "none"), TRACKING_BACKENDS)
    positive("tracking.every", tracking.get("every", 1000))
    for key in ("dir", "experiment"):
        value = tracking.get(key)
        if value is not None and (not isinstance(value, str) or not value.strip()):
            raise ConfigError(f"tracking.{key} must be a non-empty string or null, got {value!r}")
    every = cfg.get("progress_every", 0)
    if isinstance(every, bool) or not isinstance(every, (int, float)) or not 0 <= every < math.inf:
        raise ConfigError(f"progress_every must be a number of seconds >= 0, got {every!r}")
    missing = [m for m in TRACKING_MODULES.get(backend, ()) if importlib.util.find_spec(m) is None]
    if missing:
        raise ConfigError(
            f"tracking={backend} needs {', '.join(missing)}: pip install 'shepherd-rl[{backend}]'"
        )


#: where each tracking backend logs without tracking.dir, in the results folder
DEFAULT_LOGS = {"tensorboard": "tensorboard", "mlflow": "mlruns"}


def check_places(cfg: dict, out) -> None:
    """`out` and `tracking.dir` (a folder, not a URI) must not lie inside a results folder's
    runs/ (`out`'s own, for tracking.dir): what they hold would join that dataset, and
    pandas or pyarrow would fail on it or add its rows."""
    from pathlib import Path

    from shepherd.harness.store import dataset_around

    runs = dataset_around(out)
    if runs is not None:
        raise ConfigError(
            f"out={out} lies inside {runs}, the runs/ of the results folder {runs.parent}: "
            "its files would join that folder's dataset; choose a folder outside it"
        )
    tracking = cfg.get("tracking") or {}
    where = tracking.get("dir")
    if tracking.get("backend", "none") == "none" or where is None:
        return
    if re.match(r"^[A-Za-z][A-Za-z0-9+.-]+:", where):  # an MLflow tracking URI
        return
    own = (Path(out) / "runs").resolve()
    runs = own if Path(where).resolve().is_relative_to(own) else dataset_around(where)
    if runs is not None:
        raise ConfigError(
            f"tracking.dir={where} lies inside {runs}, the runs/ of the results folder "
            f"{runs.parent}: its logs would join that folder's dataset; choose a folder "
            f"outside it (by default they go to {Path(out) / DEFAULT_LOGS[tracking['backend']]})"
        )


def check_reach(reach: dict, env: dict) -> None:
    """experiment.reach: step and window (at most step) positive; the bars success in
    (0, 1] and goals > 0, both for goal tasks only."""
    positive("experiment.reach.step", reach["step"])
    positive("experiment.reach.window", reach["window"])
    if reach["window"] > reach["step"]:
        raise ConfigError(
            f"experiment.reach.window ({reach['window']}) must be at most "
            f"experiment.reach.step ({reach['step']})"
        )
    for key, check_value in (("success", share), ("goals", positive_number)):
        if reach.get(key) is None:
            continue
        checked(check_value, f"experiment.reach.{key}", reach[key])
        if env["name"] not in GOAL_ENV_NAMES:
            raise ConfigError(
                f"experiment.reach.{key} scores a goal task (env.name one of "
                f"{', '.join(GOAL_ENV_NAMES)}), got env.name={env['name']!r}"
            )
