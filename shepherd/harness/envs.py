"""A composed env config as the env layer's typed arguments: the only place that reads
an `env` dict's game keys (env/ and agents/ take `Rules`, a `GoalTask` or numbers)."""

from __future__ import annotations

from shepherd.env.goal.mazes import EPISODE_STEPS, resolve_map
from shepherd.env.goal.task import GoalTask
from shepherd.env.waterworld.rules import Rules


def game_args(env: dict) -> dict:
    """A WaterWorld env config's game arguments (`Rules`', WaterWorld's): every key but
    `name` and the run's task `events` (shepherd/lifelong)."""
    return {k: v for k, v in env.items() if k not in ("name", "events")}


def rules_of(env: dict) -> Rules:
    """The `Rules` of a WaterWorld env config (ValueError naming a bad game key)."""
    return Rules(**game_args(env))


def episode_steps(env: dict) -> int | None:
    """A goal config's episode length: `episode_steps` if set, else none in the lifelong
    protocol (one life) and the standard map's own (PointMaze_<maze>-v3's
    max_episode_steps; 300 for a user's map) in the episodic one."""
    if env.get("episode_steps") is not None:
        return int(env["episode_steps"])
    if env.get("protocol") == "lifelong":
        return None
    return standard_steps(env)


def standard_steps(env: dict) -> int:
    """A goal config's map's standard episode length (300 for a user's map)."""
    return 300 if env.get("maze_map") is not None else EPISODE_STEPS[env["maze"]]


def goal_task(env: dict) -> GoalTask:
    """The `GoalTask` of a goal config (name pointmaze or pointmass; ValueError naming a
    bad maze or map)."""
    return GoalTask(
        engine=env["name"],
        maze_map=resolve_map(env["maze"], env.get("maze_map"))[1],
        reward_type=env["reward_type"],
        continuing_task=env["continuing_task"],
        reset_target=env["reset_target"],
        episode_steps=episode_steps(env),
        standard_steps=standard_steps(env),
        lifelong=env.get("protocol") == "lifelong",
        force=env["force"],
        brake=bool(env.get("brake", False)),
    )
