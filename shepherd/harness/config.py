"""Config schemas (Hydra structured configs), their checks, and the factories they feed."""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np

from shepherd.agents.base import agent_seed_sequence
from shepherd.agents.deep import DEEP_KEYS, DEEP_KINDS, DEEP_SPEC_KEYS
from shepherd.checks import finite_number, positive_int, safe_name
from shepherd.harness.identity import fingerprint, game_identity  # noqa: F401 (their old home)

AGENT_KINDS = ("shepherd", "multi", "random", "greedy", "monolithic") + DEEP_KINDS
ENV_NAMES = ("waterworld", "ple")
BACKENDS = ("local", "ray")
#: The largest run seed: a run's seed seeds the game's legacy numpy RandomState (PLE's
#: rng=, shepherd/env/spawn.py), which takes 0..2**32 - 1; the agent's stream
#: (`agent_seed_sequence`) and sb3's seed (`shepherd.agents.deep.learner_seed`) take any of them.
MAX_SEED = 2**32 - 1


class ConfigError(ValueError):
    """A user's config value is wrong; the message names it and what is allowed."""


@dataclass
class EnvConfig:
    """The game: `shepherd.env.WaterWorld`'s arguments; name "ple" runs the real PLE.
    `dims` is the number of axes (1, 2 or 3; PLE's game is 2) and `depth` the z size,
    used only when dims = 3 (docs/dimensions.md)."""

    name: str = "waterworld"
    width: int = 48
    height: int = 48
    num_creeps: int = 8
    fps: int = 30
    collision: str = "round"
    tick_reward: float = 0.0
    win_reward: float = 5.0
    dims: int = 2
    depth: int = 48


@dataclass
class AgentConfig:
    """One composition's agent. `kind` picks the class; the other keys are its arguments
    (keys a kind does not use are ignored). `name` labels results (default: derived,
    e.g. N7 or multi_3_7_23) and names the runs' folders (`runs/agent=<name>`), so it must
    match NAME_PATTERN: letters, digits, `_ . + -`, not starting with `.` or `-`, 1-100
    characters (no `/` or `=`). Float keys must be finite; `tolerance` >= 0.

    Kinds dqn and ppo (stable-baselines3, `pip install '.[deep]'`, shepherd/agents/deep.py) read
    `gamma`, `epsilon` (DQN's final exploration rate) and three keys of their own; their
    specs hold only these, and the other kinds' specs none of the three, so that tuning one
    family changes no run hash of the other:

    - learning_rate: Adam's step size; null is the kind's default (DQN 1e-3, PPO 3e-4).
    - net_arch: hidden layer widths of the MLP (policy and value nets); null is [64, 64].
    - sb3_kwargs: any further constructor arguments of sb3's DQN or PPO, e.g.
      {buffer_size: 50000} or {n_steps: 1024, ent_coef: 0.01}; they override shepherd's
      DQN defaults (buffer 100,000, learning_starts 1,000, batch 64, train_freq 4,
      target_update_interval 1,000, exploration_fraction 0.1); PPO keeps sb3's.
    """

    kind: str = "shepherd"
    name: str | None = None
    resolutions: list[int] = field(default_factory=lambda: [7])
    priorities: list[float] | None = None
    mode: str = "weighted"
    tolerance: float = 1e-6
    alpha: float = 0.2
    gamma: float = 0.9
    epsilon: float = 0.05
    target: str = "max"
    q_init: float = 0.0
    green_weight: float = 1.0
    red_weight: float = -1.0
    red_weights: list[float] | None = None  # multi: one per resolution, over red_weight
    red_scale: str = "fixed"  # or "green_share": red weights x the board's share of greens
    offset_resolution: int = 5
    gain: float = 5.0
    velocity_bins: int = 1
    velocity_scale: float | None = None
    velocity_edges: list[float] | None = None  # non-uniform velocity bins (Shepherd)
    shared: bool = False
    learning_rate: float | None = None
    net_arch: list[int] | None = None
    sb3_kwargs: dict[str, Any] = field(default_factory=dict)


#: AgentConfig's keys that hold floats (alone, optional or in lists): all must be finite.
FLOAT_KEYS = tuple(f.name for f in fields(AgentConfig) if "float" in f.type)


@dataclass
class ReachConfig:
    """The report's "steps to reach" table (shepherd/report/reach.py): for each composition, the
    first step at which a run's reward rate over the last `window` steps reaches the mean
    rate of composition `reference` over its `window` steps up to `step`. Off while
    `reference` is null."""

    reference: str | None = None
    step: int = 50000
    window: int = 10000


@dataclass
class ExperimentConfig:
    """A list of compositions (partial agent configs over `agent`, each key of
    AgentConfig's type); none means `agent`. `name` names the default results folder
    (outputs/<name>) and, as composition names, must match NAME_PATTERN (letters, digits,
    `_ . + -`, not starting with `.` or `-`, 1-100 characters). `reach` configures the
    report only (it is not part of the runs' identity)."""

    name: str = "quick"
    compositions: list[dict[str, Any]] = field(default_factory=list)
    reach: ReachConfig = field(default_factory=ReachConfig)


@dataclass
class RayConfig:
    address: str | None = None  # "auto" joins a running cluster; None starts a local one


@dataclass
class Config:
    """`shepherd-run`'s whole config: seeds=K runs seeds first_seed..first_seed+K-1 of every
    composition (tuning runs use seeds disjoint from the reported ones, e.g. 1000 and up)."""

    env: EnvConfig = field(default_factory=EnvConfig)
    agent: AgentConfig = field(default_factory=AgentConfig)
    experiment: ExperimentConfig = field(default_factory=ExperimentConfig)
    seeds: int = 4
    first_seed: int = 0
    steps: int = 5000
    workers: int | None = None  # default: the machine's cores
    batch_size: int | None = None  # seeds stepped together; default: spread over workers
    out: str | None = None  # default: outputs/<experiment name>
    overwrite: bool = False
    backend: str = "local"
    ray: RayConfig = field(default_factory=RayConfig)
    report: bool = True  # write <out>/report/ at the end


def register() -> None:
    """Put the schemas in Hydra's ConfigStore (the YAML under conf/ extends them)."""
    from hydra.core.config_store import ConfigStore

    store = ConfigStore.instance()
    store.store(name="schema", node=Config)
    store.store(group="env", name="schema", node=EnvConfig)
    store.store(group="agent", name="schema", node=AgentConfig)


def _positive(name: str, value) -> int:
    try:
        return positive_int(name, value)
    except ValueError as err:
        raise ConfigError(str(err)) from None


def _one_of(name: str, value, allowed) -> str:
    if value not in allowed:
        raise ConfigError(f"{name} must be one of {', '.join(allowed)}; got {value!r}")
    return value


def check(cfg: dict) -> dict:
    """Check the values a schema cannot (ranges, choices, finiteness, safe names) and the
    compositions' types; return cfg unchanged. Raises ConfigError naming the key, what is
    allowed and what was given, before anything is written."""
    _check_counts(cfg)
    _one_of("backend", cfg["backend"], BACKENDS)
    _check_env(cfg["env"])
    _check_name("experiment.name", cfg["experiment"]["name"])
    _one_of("agent.kind", cfg["agent"]["kind"], AGENT_KINDS)
    check_composition_types(cfg)
    for index, spec in enumerate(compositions(cfg)):
        check_agent(spec)
        _check_name(_name_key(cfg, index), spec["name"])
        if spec["kind"] in DEEP_KINDS and cfg["env"]["name"] != "waterworld":
            raise ConfigError(
                f"agent.kind {spec['kind']} (composition {spec['name']}) runs "
                f"on env.name=waterworld only, got {cfg['env']['name']!r}"
            )
    reach = cfg["experiment"]["reach"]
    _positive("experiment.reach.step", reach["step"])
    _positive("experiment.reach.window", reach["window"])
    if reach["window"] > reach["step"]:
        raise ConfigError(
            f"experiment.reach.window ({reach['window']}) must be at most "
            f"experiment.reach.step ({reach['step']})"
        )
    return cfg


def _check_counts(cfg: dict) -> None:
    """seeds, first_seed, steps, workers, batch_size; the last seed within MAX_SEED."""
    _positive("seeds", cfg["seeds"])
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
    _positive("steps", cfg["steps"])
    for key in ("workers", "batch_size"):
        if cfg[key] is not None:
            _positive(key, cfg[key])


def _check_env(env: dict) -> None:
    _one_of("env.name", env["name"], ENV_NAMES)
    from shepherd.env.rules import Rules

    try:  # Rules checks every game key, tick_reward and win_reward finite among them
        Rules(**{k: v for k, v in env.items() if k != "name"})
    except ValueError as err:
        raise ConfigError(f"env.{err}") from None
    if env["name"] == "ple" and env.get("dims", 2) != 2:
        raise ConfigError(
            f"env.dims: the real PLE plays two axes only, got "
            f"dims={env['dims']} (use env=waterworld)"
        )
    if env["name"] == "ple":  # PLE plays the installed pygame's Rect rule only
        from shepherd.env.ple_adapter import check_collision

        try:
            check_collision(env["collision"])
        except ValueError as err:
            raise ConfigError(f"env.{err}") from None


def _check_name(key: str, value) -> None:
    try:
        safe_name(key, value)
    except ValueError as err:
        raise ConfigError(str(err)) from None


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


def check_composition_types(cfg: dict) -> None:
    """Check each composition's keys against AgentConfig's types, as Hydra checks `agent`.

    A composition is a plain mapping (ExperimentConfig.compositions is dict[str, Any]), so
    Hydra lets `alpha: abc` or `resolutions: 7` through. Each is merged onto the typed
    AgentConfig to see if OmegaConf would take it, and refused if it would not or if the
    merge would have to convert the value (a str '0.3' for a float, 1 for a bool): the
    spec keeps the value as written, since run hashes are a fingerprint of it, so only
    values the merge leaves as they are (an int for a float: 1 == 1.0) may pass."""
    from omegaconf import OmegaConf
    from omegaconf.errors import ValidationError

    schema = OmegaConf.structured(AgentConfig)
    types = {f.name: f.type for f in fields(AgentConfig)}
    for index, item in enumerate(cfg["experiment"]["compositions"] or []):
        known = {k: v for k, v in item.items() if k in types}  # unknown: compositions()
        where = f"experiment.compositions[{index}]"
        if isinstance(item.get("name"), str):
            where += f" ({item['name']})"
        try:
            typed = OmegaConf.to_container(OmegaConf.merge(schema, known))
        except ValidationError as err:
            key = re.split(r"[.\[]", err.full_key or "", maxsplit=1)[0]
            if key not in known:
                raise ConfigError(f"{where}: {str(err).splitlines()[0]}") from None
            typed = {key: _NOT_TAKEN}
        for key, value in known.items():
            if not _unchanged(value, typed.get(key, value)):
                raise ConfigError(
                    f"{where}: {key} must be of type {types[key]} (as agent.{key}), got {value!r}"
                )


_NOT_TAKEN = object()  # the typed merge refused the value


def _unchanged(raw, typed) -> bool:
    """Whether the typed merge kept `raw` as it is: equal, and a bool, str, list or mapping
    where it was one (so 1 for True or '0.3' for 0.3 count as changed, 0 for 0.0 not)."""
    if isinstance(raw, (list, tuple)) or isinstance(typed, (list, tuple)):
        return (
            isinstance(raw, (list, tuple))
            and isinstance(typed, (list, tuple))
            and len(raw) == len(typed)
            and all(map(_unchanged, raw, typed))
        )
    if isinstance(raw, dict) or isinstance(typed, dict):
        return (
            isinstance(raw, dict)
            and isinstance(typed, dict)
            and raw.keys() == typed.keys()
            and all(_unchanged(raw[k], typed[k]) for k in raw)
        )
    for kind in (bool, str):
        if isinstance(raw, kind) != isinstance(typed, kind):
            return False
    if isinstance(raw, float) and isinstance(typed, float) and math.isnan(raw):
        return math.isnan(typed)  # NaN is kept; the finiteness check names it
    return raw == typed


def check_agent(spec: dict) -> None:
    """Check one composition's agent values without building it (N90 is 1.3 GB)."""
    from shepherd.agents.ids import TARGETS
    from shepherd.agents.multi import COMBINATION_MODES
    from shepherd.agents.shepherd import RED_SCALES

    where = f"(composition {spec['name']})"
    _one_of(f"agent.kind {where}", spec["kind"], AGENT_KINDS)
    _check_numbers(spec, where)
    if spec["kind"] in DEEP_KINDS:
        _check_deep(spec, where)
        return
    if not spec["resolutions"]:
        raise ConfigError(f"agent.resolutions {where} must list at least one resolution")
    for n in spec["resolutions"]:
        _positive(f"agent.resolutions {where}", n)
    _positive(f"agent.offset_resolution {where}", spec["offset_resolution"])
    _positive(f"agent.velocity_bins {where}", spec["velocity_bins"])
    if spec["velocity_scale"] is not None and not spec["velocity_scale"] > 0:
        raise ConfigError(
            f"agent.velocity_scale {where} must be a positive number of px/s "
            f"or null, got {spec['velocity_scale']!r}"
        )
    _check_velocity_edges(spec, where)
    for key in ("alpha", "gamma", "epsilon"):
        if not 0.0 <= spec[key] <= 1.0:
            raise ConfigError(f"agent.{key} {where} must be in [0, 1], got {spec[key]!r}")
    _one_of(f"agent.target {where}", spec["target"], TARGETS)
    _one_of(f"agent.mode {where}", spec["mode"], COMBINATION_MODES)
    _one_of(f"agent.red_scale {where}", spec.get("red_scale", "fixed"), RED_SCALES)
    if spec["kind"] == "shepherd" and len(spec["resolutions"]) != 1:
        raise ConfigError(
            f"agent.resolutions {where}: a shepherd has one resolution, got "
            f"{spec['resolutions']} (use kind=multi for several)"
        )
    _check_per_resolution(spec, where)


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


def _check_per_resolution(spec: dict, where: str) -> None:
    """priorities and red_weights: one number per resolution, and red_weights multi's only."""
    for key in ("priorities", "red_weights"):
        values = spec.get(key)
        if spec["kind"] != "multi" or values is None:
            continue
        if len(values) != len(spec["resolutions"]) or not all(
            isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
            for v in values
        ):
            raise ConfigError(
                f"agent.{key} {where} must give one finite number per "
                f"resolution {spec['resolutions']}, or null; got {list(values)!r}"
            )
    if spec.get("red_weights") is not None and spec["kind"] != "multi":
        raise ConfigError(
            f"agent.red_weights {where} is for kind=multi (one per resolution); "
            f"a {spec['kind']} takes agent.red_weight"
        )


def _check_velocity_edges(spec: dict, where: str) -> None:
    edges = spec.get("velocity_edges")
    if edges is None:
        return
    from shepherd.agents.grid import EdgeGrid

    try:  # EdgeGrid's own check, on numbers only (numpy would take True as 1.0)
        if not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in edges):
            raise ValueError
        EdgeGrid(edges, dims=1)
    except ValueError:
        raise ConfigError(
            f"agent.velocity_edges {where} must be strictly increasing numbers "
            f"(px/s), at least one, or null; got {list(edges)!r}"
        ) from None
    if spec["velocity_bins"] != len(edges) + 1:
        raise ConfigError(
            f"agent.velocity_edges {where} make {len(edges) + 1} bins per axis: "
            f"set agent.velocity_bins={len(edges) + 1} (got "
            f"{spec['velocity_bins']})"
        )


def _check_deep(spec: dict, where: str) -> None:
    from shepherd.agents.deep import check_deep

    for key in ("gamma", "epsilon"):
        if not 0.0 <= spec[key] <= 1.0:
            raise ConfigError(f"agent.{key} {where} must be in [0, 1], got {spec[key]!r}")
    try:
        check_deep(spec, where)
    except ValueError as err:
        raise ConfigError(str(err)) from None


def composition_name(spec: dict) -> str:
    """The composition's `name`, or one derived from its kind and resolutions (N7,
    multi_3_7_23, random). Raises ConfigError if a Shepherd's name would need a resolution
    and there is none."""
    if spec.get("name"):
        return str(spec["name"])
    if spec["kind"] in ("shepherd", "multi") and not spec["resolutions"]:
        raise ConfigError(
            f"agent.resolutions must list at least one resolution for kind "
            f"{spec['kind']}, got {spec['resolutions']!r}"
        )
    if spec["kind"] == "shepherd":
        return f"N{spec['resolutions'][0]}"
    if spec["kind"] == "multi":
        return "multi_" + "_".join(str(n) for n in spec["resolutions"])
    return spec["kind"]


def compositions(cfg: dict) -> list[dict]:
    """The experiment's agents, each the `agent` config overridden by its composition."""
    base = dict(cfg["agent"])
    known = set(base)
    specs = []
    for index, item in enumerate(cfg["experiment"]["compositions"] or [{}]):
        unknown = set(item) - known
        if unknown:
            raise ConfigError(
                f"unknown key(s) {sorted(unknown)} in a composition of experiment "
                f"{cfg['experiment']['name']}; allowed: {sorted(known)}"
            )
        spec = {**base, **item}
        # each kind's spec holds only keys it may read, so a new or retuned key of one
        # family changes no run hash of the other
        if spec["kind"] in DEEP_KINDS:
            spec = {k: v for k, v in spec.items() if k in DEEP_SPEC_KEYS}
        else:
            for key in DEEP_KEYS:
                spec.pop(key, None)
        # keys at their old behaviour leave no trace, so runs from before them keep hashes
        for key, unset in (("velocity_edges", None), ("red_weights", None), ("red_scale", "fixed")):
            if spec.get(key, unset) == unset:
                spec.pop(key, None)
        try:
            spec["name"] = composition_name(spec)
        except ConfigError as err:
            where = (
                ""
                if not cfg["experiment"]["compositions"]
                else f"experiment.compositions[{index}]: "
            )
            raise ConfigError(f"{where}{err}") from None
        specs.append(spec)
    names = [s["name"] for s in specs]
    if len(set(names)) != len(names):
        raise ConfigError(f"composition names must differ, got {names}")
    return specs


def make_agent(spec: dict, rules, seeds: list[int]):
    """The agent of one composition for runs `seeds`, each run with its own generator."""
    from shepherd.agents.baselines import GreedyVelocityAgent, MonolithicQ, RandomAgent
    from shepherd.agents.multi import MultiShepherd
    from shepherd.agents.shepherd import Shepherd

    e = len(seeds)
    rngs = [np.random.default_rng(agent_seed_sequence(s)) for s in seeds]
    learner = dict(
        alpha=spec["alpha"], gamma=spec["gamma"], epsilon=spec["epsilon"], q_init=spec["q_init"]
    )
    shepherd = dict(
        learner,
        target=spec["target"],
        green_weight=spec["green_weight"],
        red_weight=spec["red_weight"],
        red_scale=spec.get("red_scale", "fixed"),
        velocity_bins=spec["velocity_bins"],
        velocity_scale=spec["velocity_scale"],
        velocity_edges=spec.get("velocity_edges"),
        shared=spec["shared"],
    )
    kind = spec["kind"]
    if kind in DEEP_KINDS:
        raise ConfigError(
            f"agent.kind {kind} trains through shepherd.harness.runner.run_deep, not as a "
            "lockstep Agent"
        )
    try:
        if kind == "shepherd":
            return Shepherd(spec["resolutions"][0], rules, e, rngs, **shepherd)
        if kind == "multi":
            shepherd.pop("epsilon")
            return MultiShepherd.of(
                spec["resolutions"],
                rules,
                e,
                rngs,
                spec["priorities"],
                spec["mode"],
                spec["tolerance"],
                spec["epsilon"],
                red_weights=spec.get("red_weights"),
                **shepherd,
            )
        if kind == "random":
            return RandomAgent(e, rngs, rules.num_actions)
        if kind == "greedy":
            return GreedyVelocityAgent(rules, e, spec["gain"])
        if kind == "monolithic":
            return MonolithicQ(
                rules, e, spec["resolutions"][0], spec["offset_resolution"], rng=rngs, **learner
            )
    except ValueError as err:
        raise ConfigError(f"composition {spec['name']}: {err}") from None
    raise ConfigError(f"agent.kind must be one of {', '.join(AGENT_KINDS)}; got {kind!r}")


def make_env(env: dict, num_runs: int):
    """The continuous batched game for one batch (or E real PLE games for name "ple")."""
    from shepherd.env.rules import Rules
    from shepherd.env.waterworld import WaterWorldVectorEnv

    args = {k: v for k, v in env.items() if k != "name"}
    try:
        Rules(**args)
    except ValueError as err:
        raise ConfigError(f"env: {err}") from None
    if env["name"] == "ple":
        from shepherd.env.ple_adapter import PLEVectorEnv

        if args.pop("dims", 2) != 2:
            raise ConfigError("env.dims: the real PLE plays two axes only (use env=waterworld)")
        args.pop("depth", None)
        return PLEVectorEnv(num_runs, **args, continuous=True)
    return WaterWorldVectorEnv(num_runs, **args, continuous=True)
