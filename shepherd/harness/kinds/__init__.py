"""The agent kinds' registry: one `Kind` per `agent.kind`, holding everything the harness
decides by kind: the family schema of its keys, the keys its spec keeps (so its run hashes
and _run.json), the preset a composition of it starts from, its builder, its checks, the
envs it plays and its derived name. compose, checks and factory read KINDS; none of them
names a kind.

Adding a kind is adding one entry to KINDS (and its preset, conf/agent/<preset>.yaml,
loaded as presets.<preset> by conf/config.yaml), e.g. a baseline that steers at the
nearest green:

    "nearest": Kind(
        BaselineAgentConfig,  # its keys' family (schema.py): their types and defaults
        "nearest",  # conf/agent/nearest.yaml
        keys=("kind", "name", "gain"),  # what its spec keeps: its runs' identity
        build=build_nearest,  # (spec, world, E, the E runs' generators) -> Agent
        envs=WATERWORLD_ENVS,  # elsewhere: refuse_env's message
        refuse_env=waterworld_only,
    ),

A key of a new family goes in its schema (shepherd/harness/schema.py) and, when a kind
that had no such key gains it, in UNSET at its old behaviour, so that kind's stored runs
keep their hashes.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, fields

from shepherd.harness.kinds.baselines import (
    build_greedy,
    build_monolithic,
    build_random,
    build_scripted,
    check_scripted_tasks,
    maze_only,
    waterworld_only,
)
from shepherd.harness.kinds.deep import check_deep, check_deep_env, check_deep_tasks, off_env
from shepherd.harness.kinds.tabular import (
    build_multi,
    build_shepherd,
    check_learner,
    check_shepherds,
    multi_name,
    q_bytes,
    shepherd_name,
)
from shepherd.harness.schema import (
    ENV_NAMES,
    GOAL_ENV_NAMES,
    WATERWORLD_ENVS,
    BaselineAgentConfig,
    DeepAgentConfig,
    TabularAgentConfig,
)


@dataclass(frozen=True)
class Kind:
    """One agent kind. Callables take a composition's spec (its kind's keys, UNSET's
    left out) and `where`, "(composition <name>)" for messages."""

    schema: type  # its family's dataclass (schema.py): the keys it may read
    preset: str  # a preset of conf/agent/, loaded as presets.<preset> by conf/config.yaml
    keys: tuple[str, ...] = ()  # the spec's keys, `kind` and `name` among them; () all the schema's
    # (spec, world, E, E generators) -> Agent stepping E runs in lockstep; None: trained
    # through `shepherd.harness.runner.run_deep` (sb3 owns its loop)
    build: Callable | None = None
    check: Callable | None = None  # (spec, where): its values, ConfigError naming a bad one
    envs: tuple[str, ...] = ENV_NAMES  # the env names it plays
    # (kind, envs, where, env name, kinds that play it) -> the message off `envs`
    refuse_env: Callable | None = None
    check_env: Callable | None = None  # (spec, env, where): on an env it plays
    check_tasks: Callable | None = None  # (spec, env, task events, where)
    name_of: Callable | None = None  # spec -> its derived name; None: the kind's own
    agent_events: bool = False  # takes agent.events and agent.weights (shepherd.lifelong)
    # (spec, dims) -> the float32 Q-values one run holds at most, for the sweep's memory
    # plan; None: nothing counted (the brake's action counts only where this does)
    q_bytes: Callable | None = None
    reference: bool = False  # a report draws it as a reference line, not a learner

    def __post_init__(self):
        if not self.keys:
            object.__setattr__(self, "keys", tuple(f.name for f in fields(self.schema)))


#: The deep kinds' keys (a sac spec has no epsilon: SAC explores by its entropy bonus).
DEEP_SPEC_KEYS = tuple(f.name for f in fields(DeepAgentConfig))
SAC_SPEC_KEYS = tuple(k for k in DEEP_SPEC_KEYS if k != "epsilon")
#: dqn and ppo play WaterWorld (not the real PLE) and the goal tasks; sac goal tasks only.
DEEP_ENVS = ("waterworld",) + GOAL_ENV_NAMES
MONOLITHIC_KEYS = ("kind", "name", "resolutions", "offset_resolution") + (
    "alpha",
    "gamma",
    "epsilon",
    "q_init",
)


def _shepherds(preset: str, build, name_of, first_only: bool) -> Kind:
    return Kind(
        TabularAgentConfig,
        preset,
        build=build,
        check=check_shepherds,
        name_of=name_of,
        agent_events=True,
        q_bytes=lambda spec, dims: q_bytes(spec, dims, first_only),
    )


def _deep(preset: str, keys: tuple, envs: tuple) -> Kind:
    return Kind(
        DeepAgentConfig,
        preset,
        keys=keys,
        check=check_deep,
        envs=envs,
        refuse_env=off_env,
        check_env=check_deep_env,
        check_tasks=check_deep_tasks,
    )


KINDS = {
    "shepherd": _shepherds("shepherd", build_shepherd, shepherd_name, first_only=True),
    "multi": _shepherds("multi_3_7_23", build_multi, multi_name, first_only=False),
    "random": Kind(
        BaselineAgentConfig,
        "random",
        keys=("kind", "name", "hold"),
        build=build_random,
        reference=True,
    ),
    "greedy": Kind(
        BaselineAgentConfig,
        "greedy",
        keys=("kind", "name", "gain"),
        build=build_greedy,
        envs=WATERWORLD_ENVS,
        refuse_env=waterworld_only,
        reference=True,
    ),
    "scripted": Kind(
        BaselineAgentConfig,
        "scripted",
        keys=("kind", "name", "gain"),
        build=build_scripted,
        envs=GOAL_ENV_NAMES,
        refuse_env=maze_only,
        check_tasks=check_scripted_tasks,
    ),
    "monolithic": Kind(
        BaselineAgentConfig,
        "monolithic",
        keys=MONOLITHIC_KEYS,
        build=build_monolithic,
        check=check_learner,
        envs=WATERWORLD_ENVS,
        refuse_env=waterworld_only,
    ),
    "dqn": _deep("dqn", DEEP_SPEC_KEYS, DEEP_ENVS),
    "ppo": _deep("ppo", DEEP_SPEC_KEYS, DEEP_ENVS),
    "sac": _deep("sac_her", SAC_SPEC_KEYS, GOAL_ENV_NAMES),  # shepherd/agents/deep_goal.py
}
AGENT_KINDS = tuple(KINDS)
#: The kinds that take agent events and learned goal-kind weights.
EVENTFUL_KINDS = tuple(k for k, kind in KINDS.items() if kind.agent_events)
#: The kinds a report draws as reference lines (greys, dashed), not as learners.
REFERENCE_KINDS = tuple(k for k, kind in KINDS.items() if kind.reference)
#: The Shepherds' keys: their family's. A Shepherd reads fewer (not priorities, mode,
#: tolerance, gain or offset_resolution) but its spec has always held them: dropping them
#: would give every stored Shepherd run another hash.
SHEPHERD_KEYS = KINDS["shepherd"].keys

#: Keys that leave no trace in a spec at their old behaviour, so the runs made before
#: the key existed keep their hashes.
UNSET = {
    "velocity_edges": None,
    "red_weights": None,
    "red_scale": "fixed",
    "hold": 1,
    "replay": 0,
    "hold_until": "steps",
    "hold_unit": None,
    "brake": False,
    "her": False,
    "observation": "raw",
    "weights": "given",
    "weight_rate": 0.5,
    "events": [],
    "n_step": 1,
    "n_step_max": False,
    "tilings": 1,
    "tiling_offsets": "diagonal",
}


def kind_of(name, where: str = "agent.kind") -> Kind:
    """The registry's entry of kind `name`, else ConfigError listing the kinds."""
    from shepherd.harness.schema import ConfigError

    if not isinstance(name, str) or name not in KINDS:  # a list is no kind, not a TypeError
        raise ConfigError(f"{where} must be one of {', '.join(KINDS)}; got {name!r}")
    return KINDS[name]


def spec_of(values: dict) -> dict:
    """A full agent config (`values["kind"]` one of KINDS) as its kind's spec: the kind's
    keys only, those of UNSET at their old value left out."""
    keys = KINDS[values["kind"]].keys
    # of the old value's type too: `tilings: true` is no 1 to leave out, but a value to refuse
    return {
        k: v
        for k, v in values.items()
        if k in keys and not (k in UNSET and v == UNSET[k] and type(v) is type(UNSET[k]))
    }


def check_env(spec: dict, env: dict) -> None:
    """The composition's kind on the experiment's env: one it plays (else the kind's own
    refusal), then the kind's own env checks (`Kind.check_env`)."""
    from shepherd.harness.schema import ConfigError

    kind, where = KINDS[spec["kind"]], f"(composition {spec['name']})"
    if env["name"] not in kind.envs:
        players = tuple(k for k, other in KINDS.items() if env["name"] in other.envs)
        raise ConfigError(kind.refuse_env(spec["kind"], kind.envs, where, env["name"], players))
    if kind.check_env is not None:
        kind.check_env(spec, env, where)
