"""Config schemas (Hydra structured configs), their checks, and the factories they feed."""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass, field
from typing import Any, Optional

import numpy as np

from shepherd.checks import positive_int
from shepherd.deep import DEEP_KEYS, DEEP_KINDS, DEEP_SPEC_KEYS

AGENT_KINDS = ("shepherd", "multi", "random", "greedy", "monolithic") + DEEP_KINDS
ENV_NAMES = ("waterworld", "ple")
BACKENDS = ("local", "ray")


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
    e.g. N7 or multi_3_7_23).

    Kinds dqn and ppo (stable-baselines3, `pip install '.[deep]'`, shepherd/deep.py) read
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
    name: Optional[str] = None
    resolutions: list[int] = field(default_factory=lambda: [7])
    priorities: Optional[list[float]] = None
    mode: str = "weighted"
    tolerance: float = 1e-6
    alpha: float = 0.2
    gamma: float = 0.9
    epsilon: float = 0.05
    target: str = "max"
    q_init: float = 0.0
    green_weight: float = 1.0
    red_weight: float = -1.0
    red_weights: Optional[list[float]] = None  # multi: one per resolution, over red_weight
    red_scale: str = "fixed"  # or "green_share": red weights x the board's share of greens
    offset_resolution: int = 5
    gain: float = 5.0
    velocity_bins: int = 1
    velocity_scale: Optional[float] = None
    velocity_edges: Optional[list[float]] = None  # non-uniform velocity bins (Shepherd)
    shared: bool = False
    learning_rate: Optional[float] = None
    net_arch: Optional[list[int]] = None
    sb3_kwargs: dict[str, Any] = field(default_factory=dict)


@dataclass
class ReachConfig:
    """The report's "steps to reach" table (shepherd/reach.py): for each composition, the
    first step at which a run's reward rate over the last `window` steps reaches the mean
    rate of composition `reference` over its `window` steps up to `step`. Off while
    `reference` is null."""

    reference: Optional[str] = None
    step: int = 50000
    window: int = 10000


@dataclass
class ExperimentConfig:
    """A list of compositions (partial agent configs over `agent`); none means `agent`.
    `reach` configures the report only (it is not part of the runs' identity)."""

    name: str = "quick"
    compositions: list[dict[str, Any]] = field(default_factory=list)
    reach: ReachConfig = field(default_factory=ReachConfig)


@dataclass
class RayConfig:
    address: Optional[str] = None  # "auto" joins a running cluster; None starts a local one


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
    workers: Optional[int] = None  # default: the machine's cores
    batch_size: Optional[int] = None  # seeds stepped together; default: spread over workers
    out: Optional[str] = None  # default: outputs/<experiment name>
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
    """Check the values a schema cannot (ranges, choices); return cfg. Raises ConfigError."""
    _positive("seeds", cfg["seeds"])
    if isinstance(cfg["first_seed"], bool) or not isinstance(cfg["first_seed"], int) \
            or cfg["first_seed"] < 0:
        raise ConfigError(f"first_seed must be an integer >= 0, got {cfg['first_seed']!r}")
    _positive("steps", cfg["steps"])
    for key in ("workers", "batch_size"):
        if cfg[key] is not None:
            _positive(key, cfg[key])
    _one_of("backend", cfg["backend"], BACKENDS)
    _one_of("env.name", cfg["env"]["name"], ENV_NAMES)
    from shepherd.env.rules import Rules

    try:
        Rules(**{k: v for k, v in cfg["env"].items() if k != "name"})
    except ValueError as err:
        raise ConfigError(f"env.{err}") from None
    if cfg["env"]["name"] == "ple" and cfg["env"].get("dims", 2) != 2:
        raise ConfigError(f"env.dims: the real PLE plays two axes only, got "
                          f"dims={cfg['env']['dims']} (use env=waterworld)")
    if cfg["env"]["name"] == "ple":  # PLE plays the installed pygame's Rect rule only
        from shepherd.env.ple_adapter import check_collision

        try:
            check_collision(cfg["env"]["collision"])
        except ValueError as err:
            raise ConfigError(f"env.{err}") from None
    _one_of("agent.kind", cfg["agent"]["kind"], AGENT_KINDS)
    for spec in compositions(cfg):
        check_agent(spec)
        if spec["kind"] in DEEP_KINDS and cfg["env"]["name"] != "waterworld":
            raise ConfigError(f"agent.kind {spec['kind']} (composition {spec['name']}) runs "
                              f"on env.name=waterworld only, got {cfg['env']['name']!r}")
    reach = cfg["experiment"]["reach"]
    _positive("experiment.reach.step", reach["step"])
    _positive("experiment.reach.window", reach["window"])
    if reach["window"] > reach["step"]:
        raise ConfigError(f"experiment.reach.window ({reach['window']}) must be at most "
                          f"experiment.reach.step ({reach['step']})")
    return cfg


def check_agent(spec: dict) -> None:
    """Check one composition's agent values without building it (N90 is 1.3 GB)."""
    from shepherd.ids import TARGETS
    from shepherd.shepherd import COMBINATION_MODES, RED_SCALES

    where = f"(composition {spec['name']})"
    _one_of(f"agent.kind {where}", spec["kind"], AGENT_KINDS)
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
        raise ConfigError(f"agent.velocity_scale {where} must be a positive number of px/s "
                          f"or null, got {spec['velocity_scale']!r}")
    _check_velocity_edges(spec, where)
    for key in ("alpha", "gamma", "epsilon"):
        if not 0.0 <= spec[key] <= 1.0:
            raise ConfigError(f"agent.{key} {where} must be in [0, 1], got {spec[key]!r}")
    _one_of(f"agent.target {where}", spec["target"], TARGETS)
    _one_of(f"agent.mode {where}", spec["mode"], COMBINATION_MODES)
    _one_of(f"agent.red_scale {where}", spec.get("red_scale", "fixed"), RED_SCALES)
    if spec["kind"] == "shepherd" and len(spec["resolutions"]) != 1:
        raise ConfigError(f"agent.resolutions {where}: a shepherd has one resolution, got "
                          f"{spec['resolutions']} (use kind=multi for several)")
    for key in ("priorities", "red_weights"):
        values = spec.get(key)
        if spec["kind"] != "multi" or values is None:
            continue
        if len(values) != len(spec["resolutions"]) or not all(
                isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
                for v in values):
            raise ConfigError(f"agent.{key} {where} must give one finite number per "
                              f"resolution {spec['resolutions']}, or null; got {list(values)!r}")
    if spec.get("red_weights") is not None and spec["kind"] != "multi":
        raise ConfigError(f"agent.red_weights {where} is for kind=multi (one per resolution); "
                          f"a {spec['kind']} takes agent.red_weight")


def _check_velocity_edges(spec: dict, where: str) -> None:
    edges = spec.get("velocity_edges")
    if edges is None:
        return
    from shepherd.grid import EdgeGrid

    try:  # EdgeGrid's own check, on numbers only (numpy would take True as 1.0)
        if not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in edges):
            raise ValueError
        EdgeGrid(edges, dims=1)
    except ValueError:
        raise ConfigError(f"agent.velocity_edges {where} must be strictly increasing numbers "
                          f"(px/s), at least one, or null; got {list(edges)!r}") from None
    if spec["velocity_bins"] != len(edges) + 1:
        raise ConfigError(f"agent.velocity_edges {where} make {len(edges) + 1} bins per axis: "
                          f"set agent.velocity_bins={len(edges) + 1} (got "
                          f"{spec['velocity_bins']})")


def _check_deep(spec: dict, where: str) -> None:
    from shepherd.deep import check_deep

    for key in ("gamma", "epsilon"):
        if not 0.0 <= spec[key] <= 1.0:
            raise ConfigError(f"agent.{key} {where} must be in [0, 1], got {spec[key]!r}")
    try:
        check_deep(spec, where)
    except ValueError as err:
        raise ConfigError(str(err)) from None


def composition_name(spec: dict) -> str:
    if spec.get("name"):
        return str(spec["name"])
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
    for item in cfg["experiment"]["compositions"] or [{}]:
        unknown = set(item) - known
        if unknown:
            raise ConfigError(f"unknown key(s) {sorted(unknown)} in a composition of experiment "
                              f"{cfg['experiment']['name']}; allowed: {sorted(known)}")
        spec = {**base, **item}
        # each kind's spec holds only keys it may read, so a new or retuned key of one
        # family changes no run hash of the other
        if spec["kind"] in DEEP_KINDS:
            spec = {k: v for k, v in spec.items() if k in DEEP_SPEC_KEYS}
        else:
            for key in DEEP_KEYS:
                spec.pop(key, None)
        # keys at their old behaviour leave no trace, so runs from before them keep hashes
        for key, unset in (("velocity_edges", None), ("red_weights", None),
                           ("red_scale", "fixed")):
            if spec.get(key, unset) == unset:
                spec.pop(key, None)
        spec["name"] = composition_name(spec)
        specs.append(spec)
    names = [s["name"] for s in specs]
    if len(set(names)) != len(names):
        raise ConfigError(f"composition names must differ, got {names}")
    return specs


def game_identity(env: dict) -> dict:
    """The env config keys that change the game: `dims` only when not PLE's 2, `depth`
    only when there is a z axis. So D = 2 runs keep the hashes they had before `dims`."""
    dims = env.get("dims", 2)
    return {k: v for k, v in env.items()
            if not (k == "dims" and dims == 2) and not (k == "depth" and dims != 3)}


def fingerprint(data: dict) -> str:
    """A short stable hash of a JSON-able dict."""
    text = json.dumps(data, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def agent_seed_sequence(seed: int) -> np.random.SeedSequence:
    """The agent's stream of run `seed` (the game uses the seed itself, as PLE's rng=)."""
    return np.random.SeedSequence(seed).spawn(1)[0]


def make_agent(spec: dict, rules, seeds: list[int]):
    """The agent of one composition for runs `seeds`, each run with its own generator."""
    from shepherd.baselines import GreedyVelocityAgent, MonolithicQ, RandomAgent
    from shepherd.shepherd import MultiShepherd, Shepherd

    e = len(seeds)
    rngs = [np.random.default_rng(agent_seed_sequence(s)) for s in seeds]
    learner = dict(alpha=spec["alpha"], gamma=spec["gamma"], epsilon=spec["epsilon"],
                   q_init=spec["q_init"])
    shepherd = dict(learner, target=spec["target"], green_weight=spec["green_weight"],
                    red_weight=spec["red_weight"], red_scale=spec.get("red_scale", "fixed"),
                    velocity_bins=spec["velocity_bins"],
                    velocity_scale=spec["velocity_scale"],
                    velocity_edges=spec.get("velocity_edges"), shared=spec["shared"])
    kind = spec["kind"]
    if kind in DEEP_KINDS:
        raise ConfigError(f"agent.kind {kind} trains through shepherd.deep.run_deep, not as "
                          "a lockstep Agent")
    try:
        if kind == "shepherd":
            return Shepherd(spec["resolutions"][0], rules, e, rngs, **shepherd)
        if kind == "multi":
            shepherd.pop("epsilon")
            return MultiShepherd.of(spec["resolutions"], rules, e, rngs, spec["priorities"],
                                    spec["mode"], spec["tolerance"], spec["epsilon"],
                                    red_weights=spec.get("red_weights"), **shepherd)
        if kind == "random":
            return RandomAgent(e, rngs, rules.num_actions)
        if kind == "greedy":
            return GreedyVelocityAgent(rules, e, spec["gain"])
        if kind == "monolithic":
            return MonolithicQ(rules, e, spec["resolutions"][0], spec["offset_resolution"],
                               rng=rngs, **learner)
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
