"""The checks of a config's game (`env`): WaterWorld's keys (EnvConfig) or a goal task's
(GoalEnvConfig), and the packages the game needs."""

from __future__ import annotations

from shepherd.checks import share
from shepherd.harness.check_common import checked, one_of
from shepherd.harness.schema import (
    ENV_NAMES,
    GOAL_ENV_NAMES,
    MAX_CREEPS,
    MAZE_PROTOCOLS,
    ConfigError,
)


def check_env(env: dict) -> None:
    """env.name one of ENV_NAMES, then its game's keys."""
    one_of("env.name", env["name"], ENV_NAMES)
    if env["name"] in GOAL_ENV_NAMES:
        check_goal_env(env)
        return
    from shepherd.harness.envs import rules_of

    try:  # Rules checks every game key, tick_reward and win_reward finite among them
        rules_of(env)
    except ValueError as err:
        raise ConfigError(f"env.{err}") from None
    check_creeps("env.num_creeps", env["num_creeps"])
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


def check_creeps(key: str, count: int) -> None:
    """A board's creeps: at most MAX_CREEPS, as a step's catches are stored as int8."""
    if count > MAX_CREEPS:
        raise ConfigError(
            f"{key} must be at most {MAX_CREEPS} (steps.parquet counts a step's catches "
            f"in int8), got {count}"
        )


#: The keys a goal task needs (GoalEnvConfig's without defaults elsewhere)
GOAL_KEYS = ("maze", "reward_type", "protocol", "force", "continuing_task", "reset_target")


def check_goal_env(env: dict) -> None:
    """A goal task's keys (GoalEnvConfig): the maze or map, the protocol and its flags."""
    from shepherd.env.goal import pointmaze
    from shepherd.env.goal.mazes import resolve_map

    if env["name"] == "pointmaze" and not pointmaze.robotics_installed():
        raise ConfigError(f"env.name: {pointmaze.INSTALL_HINT}, or use env=pointmass")
    for key in GOAL_KEYS:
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
    one_of("env.reward_type", env["reward_type"], ("sparse", "dense"))
    one_of("env.protocol", env["protocol"], MAZE_PROTOCOLS)
    checked(share, "env.force", env["force"])  # a share of the full force
    if not isinstance(env.get("brake", False), bool):
        raise ConfigError(f"env.brake must be true or false, got {env['brake']!r}")
    steps = env.get("episode_steps")
    if steps is not None and (isinstance(steps, bool) or not isinstance(steps, int) or steps < 1):
        raise ConfigError(f"env.episode_steps must be an integer >= 1 or null, got {steps!r}")
    if env["protocol"] == "lifelong":
        _check_lifelong(env, steps)


def _check_lifelong(env: dict, steps) -> None:
    """The lifelong protocol: continuing_task and reset_target true, no episode_steps."""
    wrong = [f"{k}={env[k]}".lower() for k in ("continuing_task", "reset_target") if not env[k]]
    if wrong or steps is not None:
        given = ", ".join(wrong + ([f"episode_steps={steps}"] if steps is not None else []))
        raise ConfigError(
            "env.protocol=lifelong is one life with the goal re-drawn when reached: it "
            f"needs continuing_task=true, reset_target=true and episode_steps=null; got "
            f"{given} (use env=pointmaze_lifelong)"
        )


def check_ple_installed(env: dict) -> None:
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
