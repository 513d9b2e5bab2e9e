"""The checks of a composed config: the values a schema cannot check (ranges, choices,
finiteness, safe names) and the compositions' types, before anything is written.

`check` runs them all; each part lives in a module of its own: check_run (seeds, backend,
tracking, places, reach), check_env (the game), check_types (presets' and compositions'
types), check_events (events), and each agent kind's own checks in its registry entry
(`shepherd.harness.kinds.KINDS`)."""

from __future__ import annotations

from shepherd.checks import composition_name, finite_number
from shepherd.harness.check_common import check_name, positive
from shepherd.harness.check_env import check_env, check_ple_installed
from shepherd.harness.check_events import check_events
from shepherd.harness.check_run import (  # noqa: F401  (check_places: cli/run.py's)
    check_backend,
    check_counts,
    check_places,
    check_reach,
    check_tracking,
)
from shepherd.harness.check_types import check_composition_types
from shepherd.harness.compose import compositions, preset
from shepherd.harness.kinds import check_env as check_kind_env
from shepherd.harness.kinds import kind_of
from shepherd.harness.schema import FLOAT_KEYS, GOAL_ENV_NAMES, ConfigError

__all__ = ["ConfigError", "check", "check_agent", "check_composition_types", "check_places"]


def check(cfg: dict) -> dict:
    """Check the values a schema cannot (ranges, choices, finiteness, safe names) and the
    compositions' types; return cfg unchanged. Raises ConfigError naming the key, what is
    allowed and what was given, before anything is written."""
    check_counts(cfg)
    check_backend(cfg["backend"])
    check_tracking(cfg)
    check_env(cfg["env"])
    check_name("experiment.name", cfg["experiment"]["name"])
    kind_of(cfg["agent"]["kind"])
    check_composition_types(cfg)
    for name in cfg.get("presets") or {}:
        kind_of(preset(cfg, name)["kind"], f"presets.{name}.kind")
    for index, spec in enumerate(compositions(cfg)):
        check_agent(spec)
        check_name(_name_key(cfg, index), spec["name"], composition_name)
        _check_brake(spec, cfg["env"])
        check_kind_env(spec, cfg["env"])
        check_events(spec, cfg)
    check_reach(cfg["experiment"]["reach"], cfg["env"])
    check_ple_installed(cfg["env"])
    return cfg


def check_agent(spec: dict) -> None:
    """Check one composition's agent values without building it (N90 is 1.3 GB): what
    every kind's spec may hold, then its kind's own checks (`Kind.check`)."""
    where = f"(composition {spec['name']})"
    kind = kind_of(spec["kind"], f"agent.kind {where}")
    _check_numbers(spec, where)
    if "hold" in spec:
        positive(f"agent.hold {where}", spec["hold"])
    kind_check = kind.check
    if kind_check is not None:
        kind_check(spec, where)


def _check_brake(spec: dict, env: dict) -> None:
    """agent.brake: a bool, true on a goal task only."""
    goal_task = env["name"] in GOAL_ENV_NAMES
    brake = spec.get("brake", False)
    if not isinstance(brake, bool) or (brake and not goal_task):
        raise ConfigError(
            f"agent.brake (composition {spec['name']}) adds the brake action on a goal "
            f"task (env.name one of {', '.join(GOAL_ENV_NAMES)}): true or false; got "
            f"{brake!r} on env.name={env['name']}"
        )


def _check_numbers(spec: dict, where: str) -> None:
    """Every float key the spec holds is finite, and `tolerance` >= 0.

    The agents refuse an inf or NaN too, but only when they are built in the workers,
    after experiment.json is written. Lexicographic combination keeps the actions within
    `tolerance` of the best: below 0 none is, and the Multi-Shepherd acts at random."""
    for key in FLOAT_KEYS:
        value = spec.get(key)
        if value is None:
            continue
        many = isinstance(value, (list, tuple))
        try:
            for v in value if many else [value]:
                finite_number(key, v)
        except ValueError:
            what = "a list of finite numbers" if many else "a finite number"
            raise ConfigError(f"agent.{key} {where} must be {what}, got {value!r}") from None
    if spec.get("tolerance", 0.0) < 0:
        raise ConfigError(
            f"agent.tolerance {where} must be a finite number >= 0 (the near-tie "
            f"width of mode lexicographic, in field units; below 0 no action is "
            f"near the best and the agent acts at random), got "
            f"{spec['tolerance']!r}"
        )


def _name_key(cfg: dict, index: int) -> str:
    """Which key gave composition `index` its name (for messages)."""
    items = cfg["experiment"]["compositions"]
    if items and items[index].get("name"):
        return f"experiment.compositions[{index}].name"
    if cfg["agent"].get("name"):
        return "agent.name"
    return (
        f"the derived name of experiment.compositions[{index}]"
        if items
        else "the derived name of agent"
    )
