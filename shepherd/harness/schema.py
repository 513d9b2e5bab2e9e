"""The config schemas (Hydra structured configs) and their registration in Hydra's store."""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from typing import Any, Optional

#: WaterWorld's games (EnvConfig) and the goal tasks (GoalEnvConfig, shepherd/env/goal/vector.py)
WATERWORLD_ENVS = ("waterworld", "ple")
GOAL_ENV_NAMES = ("pointmaze", "pointmass")
ENV_NAMES = WATERWORLD_ENVS + GOAL_ENV_NAMES
MAZE_PROTOCOLS = ("episodic", "lifelong")
BACKENDS = ("local", "ray")
TRACKING_BACKENDS = ("none", "tensorboard", "mlflow")
#: The largest run seed: a run's seed seeds the game's legacy numpy RandomState (PLE's
#: rng=, shepherd/env/waterworld/spawn.py), which takes 0..2**32 - 1; the agent's stream
#: (`agent_seed_sequence`) and sb3's seed (`shepherd.agents.deep.learner_seed`) take any of them.
MAX_SEED = 2**32 - 1
#: The most creeps a board may have: steps.parquet counts a step's catches as int8
#: (shepherd.harness.store.SCHEMA), and every creep may be caught on one step.
MAX_CREEPS = 127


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
    events: list[Any] = field(default_factory=list)  # task events (shepherd/harness/events.py)


@dataclass
class GoalEnvConfig:
    """A goal task (docs/maze.md): Gymnasium-Robotics' PointMaze (name "pointmaze", MuJoCo,
    the `maze` extra) or its pure-numpy stand-in (name "pointmass", shepherd/env/goal/pointmass.py).

    - maze: UMaze, Open, Medium or Large (PointMaze's maps); maze_map, a user's map (rows of
      1 wall / 0 free / "g" goal / "r" start / "c" both), replaces it.
    - reward_type: sparse or dense; continuing_task, reset_target: PointMaze's own.
    - protocol: episodic (episodes of episode_steps, success scored at an episode's last
      step) or lifelong (one life: continuing_task and reset_target true, no time limit;
      goals reached per 1,000 steps).
    - episode_steps: null is the map's standard length (UMaze 300, Open 300, Medium 600,
      Large 800; a user's map 300), none in the lifelong protocol.
    - force: the magnitude of an action's push (1, the full force).
    - brake: a sixth discrete action pushing against the point's velocity on every axis;
      false (the default) leaves no trace in a run's hash.
    """

    name: str = "pointmaze"
    maze: str = "UMaze"
    maze_map: Optional[list[Any]] = None
    reward_type: str = "sparse"
    continuing_task: bool = True
    reset_target: bool = False
    protocol: str = "episodic"
    episode_steps: Optional[int] = None
    force: float = 1.0
    brake: bool = False  # one more discrete action: push against the velocity (env/goal/vector.py)
    events: list[Any] = field(default_factory=list)  # task events (shepherd/harness/events.py)


def open_dict_node():
    """An empty Dict[str, Any] config node that takes new keys when the rest of the config
    is struct (its type stays, so `agent.sb3_kwargs=3` is still refused)."""
    from omegaconf import DictConfig

    return DictConfig(
        {},
        key_type=str,
        element_type=Any,
        ref_type=dict[str, Any],
        is_optional=False,
        flags={"struct": False},
    )


@dataclass
class TabularAgentConfig:
    """Kinds shepherd and multi (shepherd/agents/shepherd.py, multi.py): a Shepherd of Ids
    at each of `resolutions` (one for shepherd), combined by `priorities` and `mode` within
    `tolerance`. A Shepherd's spec holds every key here, those it reads not (priorities,
    mode, tolerance, gain, offset_resolution) among them: dropping them would give every
    stored Shepherd run another hash. Float keys must be finite; `tolerance` >= 0."""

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
    n_step: int = 1  # the Ids' target horizon (agents/nstep.py); 1 is one-step Q-learning
    n_step_max: bool = False  # n_step > 1: the max over horizons 1..n_step as target
    # offset tilings (agents/tiles.py): T per Shepherd, or (multi) one per resolution
    tilings: Any = 1
    tiling_offsets: str = "diagonal"  # or "uneven": Sutton & Barto's (1, 3) displacements
    hold: int = 1  # decide every `hold` steps, learn from each decision (agents/hold.py)
    replay: int = 0  # past transitions learned again after each one (agents/replay.py)
    # "cell": a decision also ends when the point changes cell (agents/decisions.py); then
    # `hold` is a decision's longest and gamma is per `hold_unit` steps (null: hold)
    hold_until: str = "steps"
    hold_unit: Optional[int] = None
    # goal tasks: this composition's discrete actions gain the brake (env.brake for one
    # composition: its game is the experiment's, its action set has the sixth action)
    brake: bool = False
    weights: str = "given"  # or "learned": goal kinds' weights from rewards (lifelong/weights.py)
    weight_rate: float = 0.5  # the learned weights' step size
    events: list[Any] = field(default_factory=list)  # agent events (shepherd/harness/events.py)


@dataclass
class BaselineAgentConfig:
    """The simple baselines (shepherd/agents/baselines.py): random (reads `hold`), greedy
    and scripted (a steering `gain`) and monolithic (one Q-learner over its own cell and the
    nearest green's and red's offsets at `offset_resolution`). Each kind's spec holds only
    the keys it reads (`shepherd.harness.kinds.KINDS`)."""

    kind: str = "random"
    name: str | None = None
    resolutions: list[int] = field(default_factory=lambda: [7])
    alpha: float = 0.2
    gamma: float = 0.9
    epsilon: float = 0.05
    q_init: float = 0.0
    offset_resolution: int = 5
    gain: float = 5.0
    hold: int = 1


@dataclass
class DeepAgentConfig:
    """Kinds dqn, ppo and sac (stable-baselines3, `pip install '.[deep]'`,
    shepherd/agents/deep.py; sac on goal tasks only, shepherd/agents/deep_goal.py): `gamma`,
    `epsilon` (DQN's final exploration rate; not sac) and five keys of their own; their specs
    hold only these, and the other kinds' specs none of the five, so that tuning one family
    changes no run hash of the other:

    - learning_rate: Adam's step size; null is the kind's default (DQN 1e-3, PPO 3e-4).
    - net_arch: hidden layer widths of the MLP (policy and value nets); null is [64, 64].
    - sb3_kwargs: any further constructor arguments of sb3's DQN or PPO, e.g.
      {buffer_size: 50000} or {n_steps: 1024, ent_coef: 0.01}; they override shepherd's
      DQN defaults (buffer 100,000, learning_starts 1,000, batch 64, train_freq 4,
      target_update_interval 1,000, exploration_fraction 0.1); PPO and SAC keep sb3's.
    - her: Hindsight Experience Replay (sb3's HerReplayBuffer, n_sampled_goal 4, strategy
      future; sb3_kwargs.replay_buffer_kwargs overrides them), for dqn and sac on goal
      tasks; false leaves no trace in a spec, so specs made before the key keep their hashes.
    - observation: what dqn and ppo see of WaterWorld: raw (the game's observation under
      VecNormalize, the default, leaving no trace in a spec), egocentric (the player's
      position and velocity, then each creep's kind and offset from the player, nearest
      first, scaled by the board) or egocentric_velocity (and each creep's velocity);
      shepherd/agents/egocentric.py. Goal tasks take raw only (their dict observation
      already holds the goal).
    """

    kind: str = "dqn"
    name: str | None = None
    gamma: float = 0.9
    epsilon: float = 0.05
    learning_rate: float | None = None
    net_arch: list[int] | None = None
    # open to new keys, so the documented `agent.sb3_kwargs={buffer_size: 50000}` works:
    # Hydra merges a dict override into the node, which a struct node refuses
    sb3_kwargs: dict[str, Any] = field(default_factory=open_dict_node)
    her: bool = False
    observation: str = "raw"  # deep kinds on WaterWorld: raw, egocentric, egocentric_velocity


#: The agent schemas, one per kind family; `shepherd.harness.kinds.KINDS` gives each kind
#: its family. The first one's `kind` default is AgentConfig's.
AGENT_FAMILIES = (TabularAgentConfig, BaselineAgentConfig, DeepAgentConfig)


def union_schema(name: str, families: tuple, doc: str) -> type:
    """One dataclass with every family's keys (in family order), for the config node that
    may hold any kind: a key two families share must have one type and one default there
    (else TypeError at import), so a spec's value does not depend on the family it came by."""
    from dataclasses import MISSING, make_dataclass

    merged: dict[str, Any] = {}  # key: (its first family's field, that field's default)
    for family in families:
        for f in fields(family):
            default = _plain(f.default if f.default_factory is MISSING else f.default_factory())
            if f.name not in merged:
                merged[f.name] = (f, default)
            elif f.name != "kind" and (merged[f.name][0].type, merged[f.name][1]) != (
                f.type,
                default,
            ):
                raise TypeError(f"{family.__name__}.{f.name} differs from {name}'s")
    specs = [
        (n, f.type, field(default=f.default, default_factory=f.default_factory))
        for n, (f, _) in merged.items()
    ]
    return make_dataclass(name, specs, namespace={"__doc__": doc, "__module__": __name__})


def _plain(value):
    """A default as plain data (an OmegaConf node's contents), to compare two families'."""
    if isinstance(value, type(None) | bool | int | float | str | list):
        return value
    from omegaconf import OmegaConf

    return OmegaConf.to_container(value)


AgentConfig = union_schema(
    "AgentConfig",
    AGENT_FAMILIES,
    """One composition's agent: `kind` picks the class (`shepherd.harness.kinds.KINDS`),
    the other keys are its arguments, the union of the kind families' schemas
    (TabularAgentConfig, BaselineAgentConfig, DeepAgentConfig): `agent` may be switched to
    any kind on the command line (`agent.kind=dqn`), and a kind's spec keeps only its own
    keys. `name` labels results (default: derived, e.g. N7 or multi_3_7_23) and names the
    runs' folders (`runs/agent=<name>`), so it must match NAME_PATTERN: letters, digits,
    `_ . + -`, not starting with `.` or `-`, 1-100 characters (no `/` or `=`).""",
)

#: AgentConfig's keys that hold floats (alone, optional or in lists): all must be finite.
FLOAT_KEYS = tuple(f.name for f in fields(AgentConfig) if "float" in f.type)


@dataclass
class ReachConfig:
    """The report's "steps to reach" tables (shepherd/report/reach.py, report-only: in no
    run's identity). For each composition, the first step at which a run's trailing
    `window`-step score reaches a bar; the mean over the seeds that reach it (the goal
    bars' tables add the median and how many never do).

    - reference, step: the bar is the mean reward rate of composition `reference` over its
      `window` steps up to `step` (reach.csv). Off while `reference` is null.
    - success: a goal task's bar, a success rate in (0, 1]: the share of the episodes
      ending in the trailing window that end at the goal (reach_success.csv). Off while null.
    - goals: a goal task's bar in goals reached per 1,000 steps over the trailing window,
      a number > 0; the lifelong protocol's score (reach_goals.csv). Off while null.
    """

    reference: str | None = None
    step: int = 50000
    window: int = 10000
    success: Optional[float] = None
    goals: Optional[float] = None


@dataclass
class ExperimentConfig:
    """A list of compositions, each a partial agent config (keys of AgentConfig's types)
    over a starting agent: the preset `preset` names (one of the config's `presets`), else
    `agent` if the composition keeps its kind, else its kind's own preset (`kinds.KINDS`).
    None means `agent`. `name` names the default results folder (outputs/<name>) and, as
    composition names, must match NAME_PATTERN (letters, digits, `_ . + -`, not starting
    with `.` or `-`, 1-100 characters). `reach` configures the report only (it is not
    part of the runs' identity)."""

    name: str = "quick"
    compositions: list[dict[str, Any]] = field(default_factory=list)
    reach: ReachConfig = field(default_factory=ReachConfig)


@dataclass
class ObjectiveConfig:
    """What `shepherd-run` returns to a Hydra sweeper (Optuna, Nevergrad, Ax) as the
    trial's value: `metric` (reward, final_rate or steps_to) of `composition` (None: the
    experiment's only one), mean over seeds; `window` is final_rate's share of the run,
    `target` and `reach_window` steps_to's rate (points per 1,000 steps) and its trailing
    window (shepherd/report/objective.py). Not part of any run's identity."""

    metric: str = "reward"
    composition: Optional[str] = None
    window: float = 0.1
    target: Optional[float] = None
    reach_window: int = 10000


@dataclass
class RayConfig:
    address: str | None = None  # "auto" joins a running cluster; None starts a local one


@dataclass
class TrackingConfig:
    """Where the sweep also logs each run's curves as it runs (shepherd/harness/tracking.py),
    the stored steps' window sums; in no run's identity. Off while backend is none.

    - backend: none, tensorboard (the `tensorboard` extra) or mlflow (the `mlflow` extra).
    - dir: TensorBoard's log folder (default <out>/tensorboard); MLflow's tracking URI, or a
      folder that gets a SQLite store mlflow.db (default <out>/mlruns).
    - every: env steps per logged point; each point sums its window's reward, greens, reds
      and resets.
    - experiment: the MLflow experiment's name (default: the experiment's name).
    """

    backend: str = "none"
    dir: Optional[str] = None
    every: int = 1000
    experiment: Optional[str] = None


@dataclass
class Config:
    """`shepherd-run`'s whole config: seeds=K runs seeds first_seed..first_seed+K-1 of every
    composition (tuning runs use seeds disjoint from the reported ones, e.g. 1000 and up)."""

    # the env group's file picks its schema (conf/env/*.yaml: waterworld_schema, EnvConfig,
    # or goal_schema, GoalEnvConfig), so each game's keys are checked and no game carries
    # another's
    env: Any = None
    agent: AgentConfig = field(default_factory=AgentConfig)
    # named agents for compositions (`preset: <name>`), each a conf/agent/ file that the
    # defaults list loads with `- /agent@presets.<name>: <name>` (config.yaml, experiments);
    # untyped, as compositions are, so values keep the types they are written with
    # (shepherd.harness.checks.check_composition_types checks them)
    presets: dict[str, Any] = field(default_factory=dict)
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
    tracking: TrackingConfig = field(default_factory=TrackingConfig)
    # seconds between progress lines when stderr is not a terminal (SLURM, nohup, CI);
    # 0 prints none. On a terminal the tqdm bar shows progress instead.
    progress_every: float = 30.0
    objective: ObjectiveConfig = field(default_factory=ObjectiveConfig)


def register() -> None:
    """Put the schemas in Hydra's ConfigStore (the YAML under conf/ extends them), and the
    resolver conf/config.yaml's hydra.output_subdir reads."""
    from hydra.core.config_store import ConfigStore
    from omegaconf import OmegaConf

    # multirun jobs keep Hydra's .hydra/ (config, overrides) in their folders; a single run
    # writes nothing of Hydra's (its results folder's experiment.json says what ran)
    OmegaConf.register_new_resolver(
        "shepherd_job_subdir",
        lambda mode: ".hydra" if str(mode).endswith("MULTIRUN") else None,
        replace=True,
    )

    store = ConfigStore.instance()
    store.store(name="schema", node=Config)
    store.store(group="env", name="schema", node=EnvConfig)  # what user configs may extend
    store.store(group="env", name="waterworld_schema", node=EnvConfig)
    store.store(group="env", name="goal_schema", node=GoalEnvConfig)
    store.store(group="agent", name="schema", node=AgentConfig)
    store.store(group="tracking", name="schema", node=TrackingConfig)
