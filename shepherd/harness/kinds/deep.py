"""The deep kinds dqn, ppo and sac (stable-baselines3, shepherd/agents/deep.py): their
checks, for the registry (`shepherd.harness.kinds.KINDS`). They have no lockstep builder:
sb3 owns its loop, so they train through `shepherd.harness.runner.run_deep`."""

from __future__ import annotations

from shepherd.harness.schema import GOAL_ENV_NAMES, ConfigError


def check_deep(spec: dict, where: str) -> None:
    """gamma and epsilon in [0, 1] and the deep keys (shepherd.agents.deep.check_deep)."""
    from shepherd.agents.deep import check_deep

    for key in ("gamma", "epsilon"):
        if key in spec and not 0.0 <= spec[key] <= 1.0:
            raise ConfigError(f"agent.{key} {where} must be in [0, 1], got {spec[key]!r}")
    try:
        check_deep(spec, where)
    except ValueError as err:
        raise ConfigError(str(err)) from None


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
    starts = learning_starts(spec)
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
