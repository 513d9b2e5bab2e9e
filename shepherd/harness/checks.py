"""The checks of a composed config: the values a schema cannot check (ranges, choices,
finiteness, safe names) and the compositions' types, before anything is written."""

from __future__ import annotations

import math
import re
from dataclasses import fields

from shepherd.agents.deep import DEEP_KINDS
from shepherd.checks import (
    composition_name,
    finite_number,
    positive_int,
    positive_number,
    safe_name,
    share,
)
from shepherd.harness.compose import compositions, preset
from shepherd.harness.kinds import AGENT_KINDS
from shepherd.harness.schema import (
    BACKENDS,
    ENV_NAMES,
    FLOAT_KEYS,
    GOAL_ENV_NAMES,
    MAX_CREEPS,
    MAX_SEED,
    MAZE_PROTOCOLS,
    TRACKING_BACKENDS,
    AgentConfig,
    ConfigError,
)

#: Kinds whose model of the world is WaterWorld's (greedy's thrust impulse, monolithic's
#: red and green offsets): refused on goal tasks.
WATERWORLD_ONLY_KINDS = ("greedy", "monolithic")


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
    _check_ray(cfg["backend"])
    _check_tracking(cfg)
    _check_env(cfg["env"])
    _check_name("experiment.name", cfg["experiment"]["name"])
    _one_of("agent.kind", cfg["agent"]["kind"], AGENT_KINDS)
    check_composition_types(cfg)
    for name in cfg.get("presets") or {}:
        _one_of(f"presets.{name}.kind", preset(cfg, name)["kind"], AGENT_KINDS)
    for index, spec in enumerate(compositions(cfg)):
        check_agent(spec)
        _check_name(_name_key(cfg, index), spec["name"], composition_name)
        goal_task = cfg["env"]["name"] in GOAL_ENV_NAMES
        brake = spec.get("brake", False)
        if not isinstance(brake, bool) or (brake and not goal_task):
            raise ConfigError(
                f"agent.brake (composition {spec['name']}) adds the brake action on a goal "
                f"task (env.name one of {', '.join(GOAL_ENV_NAMES)}): true or false; got "
                f"{brake!r} on env.name={cfg['env']['name']}"
            )
        if goal_task and spec["kind"] in WATERWORLD_ONLY_KINDS:
            raise ConfigError(
                f"agent.kind {spec['kind']} (composition {spec['name']}) plays WaterWorld "
                f"only; on env.name={cfg['env']['name']} use one of "
                f"{', '.join(k for k in AGENT_KINDS if k not in WATERWORLD_ONLY_KINDS)}"
            )
        if spec["kind"] == "scripted" and not goal_task:
            raise ConfigError(
                f"agent.kind scripted (composition {spec['name']}) is a maze controller: it "
                f"needs env.name one of {', '.join(GOAL_ENV_NAMES)}, got {cfg['env']['name']!r}"
            )
        if spec["kind"] in DEEP_KINDS:
            _check_deep_env(spec, cfg["env"])
        _check_events(spec, cfg)
    reach = cfg["experiment"]["reach"]
    _positive("experiment.reach.step", reach["step"])
    _positive("experiment.reach.window", reach["window"])
    if reach["window"] > reach["step"]:
        raise ConfigError(
            f"experiment.reach.window ({reach['window']}) must be at most "
            f"experiment.reach.step ({reach['step']})"
        )
    _check_reach_bars(reach, cfg["env"])
    _check_ple_installed(cfg["env"])
    return cfg


def _check_ple_installed(env: dict) -> None:
    """env=ple needs the real PLE's package: without it every batch would fail in the
    workers, after experiment.json is written. Checked last, so that a config wrong for
    the real PLE says so wherever it is not installed."""
    if env["name"] != "ple":
        return
    from shepherd.env.waterworld.ple_adapter import import_ple

    try:
        import_ple()
    except ImportError as err:
        raise ConfigError(f"env=ple: {err}") from None


def _check_ray(backend: str) -> None:
    """backend=ray needs Ray installed: refused here, before the folder and its lock are
    made, not when the sweep starts its batches."""
    import importlib.util

    if backend == "ray" and importlib.util.find_spec("ray") is None:
        raise ConfigError("backend=ray needs Ray: python -m pip install 'shepherd-rl[ray]'")


#: The modules each tracking backend needs, and the extra that installs them
TRACKING_MODULES = {"tensorboard": ("tensorboard",), "mlflow": ("mlflow", "sqlalchemy", "alembic")}


def _check_tracking(cfg: dict) -> None:
    """`tracking` (TrackingConfig) and `progress_every`; a backend whose package is not
    installed is refused here, before a run starts, not after the first batch."""
    import importlib.util

    tracking = cfg.get("tracking") or {}
    backend = _one_of("tracking.backend", tracking.get("backend", "none"), TRACKING_BACKENDS)
    _positive("tracking.every", tracking.get("every", 1000))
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


def _check_events(spec: dict, cfg: dict) -> None:
    """A composition's agent events and `weights`, and the task events it must play
    (shepherd/lifelong/events.py); ConfigError naming the bad event or key."""
    from shepherd.harness.factory import world_of
    from shepherd.lifelong.agent import check_plan
    from shepherd.lifelong.events import agent_events, task_events
    from shepherd.lifelong.weights import relabels

    env, where = cfg["env"], f"(composition {spec['name']})"
    try:
        tasks = task_events(env, cfg["steps"])
        events = agent_events(spec, cfg["steps"])
        check_plan(spec, events, world_of(env).dims)
    except ValueError as err:  # EventError among them
        raise ConfigError(f"{err} {where}") from None
    if "weights" in spec:
        _one_of(f"agent.weights {where}", spec["weights"], ("given", "learned"))
    if spec.get("weights") == "learned":  # read by the learned weights only
        try:
            share(f"agent.weight_rate {where}", spec.get("weight_rate", 0.5))
        except ValueError as err:
            raise ConfigError(f"{err} (the learned weights' step size)") from None
    if relabels(spec, events) and env["name"] in GOAL_ENV_NAMES:
        raise ConfigError(
            f"agent.weights learned and agent swap events {where} read WaterWorld's two "
            f"creep kinds; a goal task (env.name={env['name']}) has one"
        )
    for event in (e for e in tasks if e.what == "num_creeps"):
        _check_creeps(f"env.events (step {event.step}) num_creeps", event.spec["num_creeps"])
    if spec["kind"] in DEEP_KINDS and any(e.what == "num_creeps" for e in tasks):
        raise ConfigError(
            f"env.events: num_creeps changes the observation's size, which the networks of "
            f"kind {spec['kind']} {where} cannot take; tabular kinds can"
        )
    if spec["kind"] == "scripted" and any(_moves_walls(env, e.spec) for e in tasks):
        raise ConfigError(
            f"env.events: kind scripted {where} plans its paths on the walls it starts "
            "with; a map switched to other walls mid-run would strand it (moving the "
            "goal or start cells is fine)"
        )


def _check_creeps(key: str, count: int) -> None:
    """A board's creeps: at most MAX_CREEPS, as a step's catches are stored as int8."""
    if count > MAX_CREEPS:
        raise ConfigError(
            f"{key} must be at most {MAX_CREEPS} (steps.parquet counts a step's catches "
            f"in int8), got {count}"
        )


def _moves_walls(env: dict, event: dict) -> bool:
    """Whether a task event switches to a map whose walls differ from the run's."""
    from shepherd.env.goal.mazes import resolve_map

    if "maze_map" not in event:
        return False
    walls = lambda rows: [[cell == 1 for cell in row] for row in rows]  # noqa: E731
    return walls(resolve_map(env["maze"], env.get("maze_map"))[1]) != walls(event["maze_map"])


def _check_reach_bars(reach: dict, env: dict) -> None:
    """experiment.reach.success in (0, 1] and goals > 0, both for goal tasks only."""
    for key, check_value in (("success", share), ("goals", positive_number)):
        if reach.get(key) is None:
            continue
        try:
            check_value(f"experiment.reach.{key}", reach[key])
        except ValueError as err:
            raise ConfigError(str(err)) from None
        if env["name"] not in GOAL_ENV_NAMES:
            raise ConfigError(
                f"experiment.reach.{key} scores a goal task (env.name one of "
                f"{', '.join(GOAL_ENV_NAMES)}), got env.name={env['name']!r}"
            )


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
    if env["name"] in GOAL_ENV_NAMES:
        _check_goal_env(env)
        return
    from shepherd.harness.envs import rules_of

    try:  # Rules checks every game key, tick_reward and win_reward finite among them
        rules_of(env)
    except ValueError as err:
        raise ConfigError(f"env.{err}") from None
    _check_creeps("env.num_creeps", env["num_creeps"])
    if env["name"] == "ple" and env.get("dims", 2) != 2:
        raise ConfigError(
            f"env.dims: the real PLE plays two axes only, got "
            f"dims={env['dims']} (use env=waterworld)"
        )
    if env["name"] == "ple":  # PLE plays the installed pygame's Rect rule only
        from shepherd.env.waterworld.ple_adapter import check_collision

        try:
            check_collision(env["collision"])
        except ValueError as err:
            raise ConfigError(f"env.{err}") from None


def _check_goal_env(env: dict) -> None:
    """A goal task's keys (GoalEnvConfig): the maze or map, the protocol and its flags."""
    from shepherd.env.goal import pointmaze
    from shepherd.env.goal.mazes import resolve_map

    if env["name"] == "pointmaze" and not pointmaze.robotics_installed():
        raise ConfigError(f"env.name: {pointmaze.INSTALL_HINT}, or use env=pointmass")

    for key in ("maze", "reward_type", "protocol", "force", "continuing_task", "reset_target"):
        if key not in env:
            raise ConfigError(
                f"env.{key} is missing: env.name={env['name']} needs GoalEnvConfig's keys "
                "(start from env=pointmaze, env=pointmaze_lifelong or env=pointmass)"
            )
    try:
        resolve_map(env["maze"], env.get("maze_map"))
    except ValueError as err:
        key = "maze_map" if env.get("maze_map") is not None else "maze"
        raise ConfigError(f"env.{key}: {err}") from None
    _one_of("env.reward_type", env["reward_type"], ("sparse", "dense"))
    _one_of("env.protocol", env["protocol"], MAZE_PROTOCOLS)
    try:  # a share of the full force
        share("env.force", env["force"])
    except ValueError as err:
        raise ConfigError(str(err)) from None
    if not isinstance(env.get("brake", False), bool):
        raise ConfigError(f"env.brake must be true or false, got {env['brake']!r}")
    steps = env.get("episode_steps")
    if steps is not None and (isinstance(steps, bool) or not isinstance(steps, int) or steps < 1):
        raise ConfigError(f"env.episode_steps must be an integer >= 1 or null, got {steps!r}")
    if env["protocol"] == "lifelong":
        wrong = [f"{k}={env[k]}".lower() for k in ("continuing_task", "reset_target") if not env[k]]
        if wrong or steps is not None:
            given = ", ".join(wrong + ([f"episode_steps={steps}"] if steps is not None else []))
            raise ConfigError(
                "env.protocol=lifelong is one life with the goal re-drawn when reached: it "
                f"needs continuing_task=true, reset_target=true and episode_steps=null; got "
                f"{given} (use env=pointmaze_lifelong)"
            )


def _check_name(key: str, value, rule=safe_name) -> None:
    try:
        rule(key, value)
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
    """Check each preset's and composition's keys against AgentConfig's types, as Hydra
    checks `agent`.

    Presets and compositions are plain mappings (Config.presets and
    ExperimentConfig.compositions hold dict[str, Any]), so Hydra lets `alpha: abc` or
    `resolutions: 7` through. Each is merged onto the typed AgentConfig to see if OmegaConf
    would take it, and refused if it would not or if the merge would have to convert the
    value (a str '0.3' for a float, 1 for a bool): the spec keeps the value as written,
    since run hashes are a fingerprint of it, so only values the merge leaves as they are
    (an int for a float: 1 == 1.0) may pass."""
    for name, values in (cfg.get("presets") or {}).items():
        preset(cfg, name)  # its keys
        _check_types(f"presets.{name}", values)
    for index, item in enumerate(cfg["experiment"]["compositions"] or []):
        where = f"experiment.compositions[{index}]"
        if isinstance(item.get("name"), str):
            where += f" ({item['name']})"
        _check_types(where, item)


def _check_types(where: str, item: dict) -> None:
    from omegaconf import OmegaConf
    from omegaconf.errors import ValidationError

    types = {f.name: f.type for f in fields(AgentConfig)}
    known = {k: v for k, v in item.items() if k in types}  # unknown: compositions()
    try:
        typed = OmegaConf.to_container(OmegaConf.merge(OmegaConf.structured(AgentConfig), known))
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
    if "hold" in spec:
        _positive(f"agent.hold {where}", spec["hold"])
    if spec["kind"] in DEEP_KINDS:
        _check_deep(spec, where)
        return
    if spec["kind"] in ("random", "greedy", "scripted"):  # a gain: _check_numbers
        return
    if not spec["resolutions"]:
        raise ConfigError(f"agent.resolutions {where} must list at least one resolution")
    for n in spec["resolutions"]:
        _positive(f"agent.resolutions {where}", n)
    _positive(f"agent.offset_resolution {where}", spec["offset_resolution"])
    for key in ("alpha", "gamma", "epsilon"):
        if not 0.0 <= spec[key] <= 1.0:
            raise ConfigError(f"agent.{key} {where} must be in [0, 1], got {spec[key]!r}")
    if spec["kind"] == "monolithic":
        return
    _positive(f"agent.velocity_bins {where}", spec["velocity_bins"])
    if spec["velocity_scale"] is not None and not spec["velocity_scale"] > 0:
        raise ConfigError(
            f"agent.velocity_scale {where} must be a positive number of px/s "
            f"or null, got {spec['velocity_scale']!r}"
        )
    _check_velocity_edges(spec, where)
    _one_of(f"agent.target {where}", spec["target"], TARGETS)
    _one_of(f"agent.mode {where}", spec["mode"], COMBINATION_MODES)
    _one_of(f"agent.red_scale {where}", spec.get("red_scale", "fixed"), RED_SCALES)
    _check_n_step(spec, where)
    if spec["kind"] == "shepherd" and len(spec["resolutions"]) != 1:
        raise ConfigError(
            f"agent.resolutions {where}: a shepherd has one resolution, got "
            f"{spec['resolutions']} (use kind=multi for several)"
        )
    _check_per_resolution(spec, where)
    _check_tilings(spec, where)
    _check_replay(spec, where)
    _check_hold_until(spec, where)


HOLD_UNTIL = ("steps", "cell")


def _check_hold_until(spec: dict, where: str) -> None:
    """hold_until: steps or cell; cell with one-step targets and no replay; hold_unit an
    integer >= 1 (or null) with cell only."""
    until, unit = spec.get("hold_until", "steps"), spec.get("hold_unit")
    _one_of(f"agent.hold_until {where}", until, HOLD_UNTIL)
    if unit is not None:
        if until != "cell":
            raise ConfigError(
                f"agent.hold_unit {where} is the steps gamma discounts when decisions end on "
                f"a cell change: it needs agent.hold_until=cell; got hold_until {until}"
            )
        _positive(f"agent.hold_unit {where}", unit)
    if until == "cell" and (spec.get("n_step", 1) != 1 or spec.get("replay", 0)):
        raise ConfigError(
            f"agent.hold_until=cell {where} learns each decision once, with its own "
            "discount: it takes neither agent.n_step > 1 nor agent.replay; got n_step "
            f"{spec.get('n_step', 1)}, replay {spec.get('replay', 0)}"
        )


#: the most transitions replayed per transition: each costs a learn step
MAX_REPLAY = 1000


def _check_replay(spec: dict, where: str) -> None:
    """replay: an integer >= 0, one-step targets only (a replayed transition has no ring of
    the steps after it)."""
    value = spec.get("replay", 0)
    if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value <= MAX_REPLAY:
        raise ConfigError(
            f"agent.replay {where} must be an integer in [0, {MAX_REPLAY}] (past transitions "
            f"learned again after each one; 0: none), got {value!r}"
        )
    if value and spec.get("n_step", 1) != 1:
        raise ConfigError(
            f"agent.replay {where} needs one-step targets (agent.n_step 1): a replayed "
            f"transition has no steps after it to bootstrap from; got n_step {spec['n_step']}"
        )


#: the most offset tilings of a resolution: each is a whole Shepherd (T tilings cost T times
#: one's memory and time, and numba compiles the stack's step anew for each count)
MAX_TILINGS = 32


def _check_tilings(spec: dict, where: str) -> None:
    """tilings: a positive integer up to MAX_TILINGS, or (multi) a list of one per
    resolution."""
    value, resolutions = spec.get("tilings", 1), spec["resolutions"]
    many = isinstance(value, (list, tuple)) and spec["kind"] == "multi"
    values = list(value) if many else [value]
    if (many and len(values) != len(resolutions)) or not all(
        isinstance(v, int) and not isinstance(v, bool) and v >= 1 for v in values
    ):
        per = f", or a list of one per resolution {resolutions}" if spec["kind"] == "multi" else ""
        raise ConfigError(
            f"agent.tilings {where} must be a positive integer (offset tilings){per}; got {value!r}"
        )
    if max(values) > MAX_TILINGS:
        raise ConfigError(
            f"agent.tilings {where} must be at most {MAX_TILINGS} per resolution (each tiling "
            f"is a whole Shepherd: T tilings cost T times its memory and time; the shipped "
            f"experiments use up to 8); got {value!r}"
        )
    if values != [1] * len(values) and spec.get("events"):
        raise ConfigError(
            f"agent.tilings {where} cannot be combined with agent.events (a tiled Shepherd "
            f"takes no attention weights); got tilings {value!r}"
        )
    from shepherd.agents.tiles import TILING_OFFSETS

    offsets = _one_of(
        f"agent.tiling_offsets {where}", spec.get("tiling_offsets", "diagonal"), TILING_OFFSETS
    )
    if offsets != "diagonal" and values == [1] * len(values):
        raise ConfigError(
            f"agent.tiling_offsets {where} {offsets} needs agent.tilings > 1 (one tiling "
            "has no offsets)"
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


def _check_n_step(spec: dict, where: str) -> None:
    n = spec.get("n_step", 1)
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ConfigError(f"agent.n_step {where} must be an integer >= 1 (1: one-step), got {n!r}")
    if n > 1 and spec["target"] == "combined":
        raise ConfigError(
            f"agent.n_step {where} > 1 needs agent.target max or mean, got target combined"
        )
    best = spec.get("n_step_max", False)
    if not isinstance(best, bool):
        raise ConfigError(f"agent.n_step_max {where} must be true or false, got {best!r}")
    if best and n == 1:
        raise ConfigError(f"agent.n_step_max {where} needs agent.n_step > 1 (got 1)")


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


#: The envs each deep kind plays: SAC's continuous force exists on goal tasks only.
DEEP_ENVS = {
    "dqn": ("waterworld",) + GOAL_ENV_NAMES,
    "ppo": ("waterworld",) + GOAL_ENV_NAMES,
    "sac": GOAL_ENV_NAMES,
}


def _check_deep_env(spec: dict, env: dict) -> None:
    """A deep kind on an env it plays; HER on a goal task, its first episode over before
    learning starts (sb3's HerReplayBuffer samples finished episodes only)."""
    where = f"(composition {spec['name']})"
    allowed = DEEP_ENVS[spec["kind"]]
    if env["name"] not in allowed:
        names = ", ".join(allowed[:-1]) + " or " + allowed[-1]
        raise ConfigError(
            f"agent.kind {spec['kind']} {where} runs on env.name={names} only, got {env['name']!r}"
        )
    observation = spec.get("observation", "raw")
    if observation != "raw" and env["name"] in GOAL_ENV_NAMES:
        raise ConfigError(
            f"agent.observation {observation} {where} encodes WaterWorld's creeps; a goal "
            f"task (env.name={env['name']}) gives its dict observation as it is: set "
            "agent.observation=raw"
        )
    if not spec.get("her"):
        return
    if env["name"] not in GOAL_ENV_NAMES:
        raise ConfigError(
            f"agent.her {where} relabels goals: it needs a goal task (env.name "
            f"{' or '.join(GOAL_ENV_NAMES)}), got {env['name']!r} (set agent.her=false)"
        )
    from shepherd.agents.deep import learning_starts
    from shepherd.agents.deep_goal import virtual_length
    from shepherd.harness.envs import goal_task

    task = goal_task(env)
    episode = virtual_length(task) or task.episode_steps
    starts = learning_starts(spec)
    if isinstance(starts, bool) or not isinstance(starts, int) or starts < episode:
        raise ConfigError(
            f"agent.sb3_kwargs.learning_starts {where} must be an integer of at least the "
            f"episode length {episode} with agent.her (HER samples finished episodes only), "
            f"got {starts!r}"
        )


def _check_deep(spec: dict, where: str) -> None:
    from shepherd.agents.deep import check_deep

    for key in ("gamma", "epsilon"):
        if key in spec and not 0.0 <= spec[key] <= 1.0:
            raise ConfigError(f"agent.{key} {where} must be in [0, 1], got {spec[key]!r}")
    try:
        check_deep(spec, where)
    except ValueError as err:
        raise ConfigError(str(err)) from None
