"""The deep kinds dqn, ppo and sac (stable-baselines3, shepherd/agents/deep.py): their
checks, for the registry (`shepherd.harness.kinds.KINDS`), and the `DeepSettings` a run
trains with, made of its spec (`deep_settings`). They have no lockstep builder: sb3 owns
its loop, so they train through `shepherd.harness.runner.run_deep`."""

from __future__ import annotations

import inspect
from typing import TYPE_CHECKING

import numpy as np

from shepherd.harness.schema import GOAL_ENV_NAMES, ConfigError

if TYPE_CHECKING:
    from shepherd.agents.deep import DeepSettings

#: sb3 constructor arguments a config may not set in agent.sb3_kwargs, and why. The run's
#: files are all under out= and its bytes repeat; these would break one or the other (or,
#: for classes, cannot be given in a config at all). shepherd's own (seed, verbose, ...)
#: are refused by `check_deep` as not passed through.
REFUSED_SB3_KWARGS = {
    "tensorboard_log": "it writes TensorBoard logs to a folder of its own, outside out=",
    "device": "shepherd trains on the CPU, one torch thread per worker, so runs repeat",
    "replay_buffer_class": "it takes a Python class, which a config cannot give",
    "rollout_buffer_class": "it takes a Python class, which a config cannot give",
    "_init_setup_model": "a run needs sb3 to set its model up",
}
#: sb3_kwargs that are keyword arguments of the buffer; sb3 passes the buffer its device.
BUFFER_KWARGS = ("replay_buffer_kwargs", "rollout_buffer_kwargs")
#: sb3's goal selection strategies (stable_baselines3.her.goal_selection_strategy).
HER_STRATEGIES = ("future", "final", "episode")
#: HerReplayBuffer arguments shepherd sets itself (sb3 passes them, or they are the env's).
HER_OWN_KWARGS = ("buffer_size", "observation_space", "action_space", "env", "device", "n_envs")


def deep_settings(spec: dict) -> DeepSettings:
    """The settings a checked dqn/ppo/sac spec trains with (her and observation at their
    UNSET values when the spec leaves them out; no epsilon for sac)."""
    from shepherd.agents.deep import DeepSettings

    arch = spec["net_arch"]
    return DeepSettings(
        kind=spec["kind"],
        gamma=spec["gamma"],
        epsilon=spec.get("epsilon"),
        learning_rate=spec["learning_rate"],
        net_arch=None if arch is None else tuple(arch),
        sb3_kwargs=dict(spec["sb3_kwargs"] or {}),
        her=bool(spec.get("her", False)),
        observation=spec.get("observation", "raw"),
    )


def check_deep(spec: dict, where: str) -> None:
    """Check a dqn/ppo/sac composition's values (and that sb3 is there) without training:
    gamma and epsilon in [0, 1], then the deep keys."""
    from shepherd.agents.deep import HER_KINDS, sb3_class
    from shepherd.agents.egocentric import OBSERVATIONS

    for key in ("gamma", "epsilon"):
        if key in spec and not 0.0 <= spec[key] <= 1.0:
            raise ConfigError(f"agent.{key} {where} must be in [0, 1], got {spec[key]!r}")
    lr = spec["learning_rate"]
    if lr is not None and (isinstance(lr, bool) or not isinstance(lr, (int, float)) or lr <= 0):
        raise ConfigError(
            f"agent.learning_rate {where} must be a positive number or "
            f"null (the kind's default), got {lr!r}"
        )
    arch = spec["net_arch"]
    if arch is not None and (
        not arch or any(isinstance(n, bool) or not isinstance(n, int) or n < 1 for n in arch)
    ):
        raise ConfigError(
            f"agent.net_arch {where} must list positive layer widths, "
            f"e.g. [64, 64], or be null; got {arch!r}"
        )
    observation = spec.get("observation", "raw")
    if observation not in OBSERVATIONS:
        raise ConfigError(
            f"agent.observation {where} must be one of {', '.join(OBSERVATIONS)}; "
            f"got {observation!r}"
        )
    if spec.get("her") and spec["kind"] not in HER_KINDS:
        raise ConfigError(
            f"agent.her {where} needs a replay buffer: kinds {', '.join(HER_KINDS)} take it, "
            f"{spec['kind']} is on-policy (set agent.her=false)"
        )
    check_sb3_kwargs(spec, where)
    # the checks above need no sb3: they name a bad key without it
    try:
        cls = sb3_class(spec["kind"], where)
    except ValueError as err:  # require_sb3's: the deep extra is missing
        raise ConfigError(str(err)) from None
    allowed = (
        set(inspect.signature(cls.__init__).parameters)
        - {"self", "policy", "env"}
        - {"seed", "verbose", "learning_rate", "gamma", "policy_kwargs"}
        - set(REFUSED_SB3_KWARGS)
    )
    unknown = sorted(set(spec["sb3_kwargs"] or {}) - allowed)
    if unknown:
        raise ConfigError(
            f"agent.sb3_kwargs {where}: {unknown} are not {cls.__name__} "
            f"arguments shepherd passes through; allowed: {sorted(allowed)}"
        )
    if spec.get("her"):
        _check_her_kwargs((spec["sb3_kwargs"] or {}).get("replay_buffer_kwargs") or {}, where)


def check_sb3_kwargs(spec: dict, where: str) -> None:
    """Refuse agent.sb3_kwargs that choose paths or devices (REFUSED_SB3_KWARGS) or hold
    an inf or NaN; needs no sb3, so a bad key is named even without the deep extra."""
    kwargs = spec["sb3_kwargs"] or {}
    for key, why in REFUSED_SB3_KWARGS.items():
        if key in kwargs:
            raise ConfigError(f"agent.sb3_kwargs.{key} {where} cannot be set: {why}")
    for key in BUFFER_KWARGS:
        inner = kwargs.get(key)
        if inner is not None and not isinstance(inner, dict):
            raise ConfigError(
                f"agent.sb3_kwargs.{key} {where} must be a mapping of the "
                f"buffer's arguments, got {inner!r}"
            )
        if inner and "device" in inner:
            raise ConfigError(
                f"agent.sb3_kwargs.{key}.device {where} cannot be set: "
                f"{REFUSED_SB3_KWARGS['device']}"
            )
    bad = next(_non_finite(kwargs, "agent.sb3_kwargs"), None)
    if bad is not None:
        raise ConfigError(f"{bad[0]} {where} must be a finite number, got {bad[1]!r}")


def _non_finite(value, key: str):
    """(key, value) of every inf or NaN float inside `value` (mappings and lists walked)."""
    if isinstance(value, dict):
        for k, v in value.items():
            yield from _non_finite(v, f"{key}.{k}")
    elif isinstance(value, (list, tuple)):
        for i, v in enumerate(value):
            yield from _non_finite(v, f"{key}[{i}]")
    elif isinstance(value, float) and not np.isfinite(value):
        yield key, value


def _check_her_kwargs(kwargs: dict, where: str) -> None:
    """agent.sb3_kwargs.replay_buffer_kwargs of a HER run: HerReplayBuffer's own arguments,
    a known strategy and a positive n_sampled_goal."""
    from shepherd.agents.deep import HER_DEFAULTS, require_sb3

    HerReplayBuffer = require_sb3().HerReplayBuffer  # sb3 is imported in agents/deep.py only

    key = "agent.sb3_kwargs.replay_buffer_kwargs"
    allowed = set(inspect.signature(HerReplayBuffer.__init__).parameters) - {"self"}
    allowed -= set(HER_OWN_KWARGS)
    unknown = sorted(set(kwargs) - allowed)
    if unknown:
        raise ConfigError(
            f"{key} {where}: {unknown} are not HerReplayBuffer arguments shepherd passes "
            f"through; allowed: {sorted(allowed)}"
        )
    strategy = kwargs.get("goal_selection_strategy", HER_DEFAULTS["goal_selection_strategy"])
    if strategy not in HER_STRATEGIES:
        raise ConfigError(
            f"{key}.goal_selection_strategy {where} must be one of "
            f"{', '.join(HER_STRATEGIES)}; got {strategy!r}"
        )
    n = kwargs.get("n_sampled_goal", HER_DEFAULTS["n_sampled_goal"])
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ConfigError(f"{key}.n_sampled_goal {where} must be an integer >= 1, got {n!r}")


def off_env(kind: str, plays: tuple, where: str, env_name: str, players: tuple) -> str:
    """The refusal of a deep kind on an env it does not play (SAC's continuous force exists
    on goal tasks only)."""
    names = ", ".join(plays[:-1]) + " or " + plays[-1]
    return f"agent.kind {kind} {where} runs on env.name={names} only, got {env_name!r}"


def check_deep_env(spec: dict, env: dict, where: str) -> None:
    """On the env it plays: raw observations on goal tasks; HER on a goal task, its first
    episode over before learning starts (sb3's HerReplayBuffer samples finished episodes
    only)."""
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
    starts = learning_starts(deep_settings(spec))
    if isinstance(starts, bool) or not isinstance(starts, int) or starts < episode:
        raise ConfigError(
            f"agent.sb3_kwargs.learning_starts {where} must be an integer of at least the "
            f"episode length {episode} with agent.her (HER samples finished episodes only), "
            f"got {starts!r}"
        )


def check_deep_tasks(spec: dict, env: dict, tasks: list, where: str) -> None:
    """No num_creeps events: they change the observation's size, fixed in the networks."""
    if any(e.what == "num_creeps" for e in tasks):
        raise ConfigError(
            f"env.events: num_creeps changes the observation's size, which the networks of "
            f"kind {spec['kind']} {where} cannot take; tabular kinds can"
        )
