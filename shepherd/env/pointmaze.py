"""Gymnasium-Robotics' PointMaze (MuJoCo) as a goal task, and the batched goal envs of a
config (`env.name` pointmaze, or pointmass for the pure-numpy stand-in).

gymnasium-robotics and mujoco are an optional extra (`pip install 'shepherd-rl[maze]'`),
imported on first use only.
"""

from __future__ import annotations

import contextlib
import importlib.util
import io

from shepherd.env.goals import GoalVectorEnv, PointArena
from shepherd.env.mazes import EPISODE_STEPS, MazeGeometry, resolve_map

#: PointMaze's speed limit per axis is 5 m/s: a Shepherd's default velocity bins span it.
MAZE_SPEED = 5.0 / 3.0

INSTALL_HINT = (
    "env=pointmaze needs gymnasium-robotics and mujoco: pip install 'shepherd-rl[maze]' "
    "(or, from a checkout, pip install -e '.[maze]')"
)


def robotics_installed() -> bool:
    """Whether gymnasium-robotics can be imported (without importing it: it is slow)."""
    return importlib.util.find_spec("gymnasium_robotics") is not None


def import_robotics():
    """gymnasium_robotics, imported quietly (1.4 prints a notice about its Adroit envs on
    stderr at import); ImportError with the install command if it is missing."""
    try:
        with contextlib.redirect_stderr(io.StringIO()):
            import gymnasium_robotics
    except ImportError as err:
        raise ImportError(f"{INSTALL_HINT} ({err})") from None
    return gymnasium_robotics


def episode_steps(env: dict) -> int | None:
    """A config's episode length: `episode_steps` if set, else none in the lifelong
    protocol (one life) and the standard map's own (PointMaze_<maze>-v3's
    max_episode_steps; 300 for a user's map) in the episodic one."""
    if env.get("episode_steps") is not None:
        return int(env["episode_steps"])
    if env.get("protocol") == "lifelong":
        return None
    return 300 if env.get("maze_map") is not None else EPISODE_STEPS[env["maze"]]


def make_goal_env(env: dict):
    """One single env of a goal-task config (name pointmaze or pointmass), with its time
    limit; the runs' envs differ only by their seeds."""
    from gymnasium.wrappers import TimeLimit

    _, maze_map = resolve_map(env["maze"], env.get("maze_map"))
    kwargs = dict(
        maze_map=maze_map,
        reward_type=env["reward_type"],
        continuing_task=env["continuing_task"],
        reset_target=env["reset_target"],
    )
    if env["name"] == "pointmass":
        from shepherd.env.pointmass import PointMassMaze

        single = PointMassMaze(**kwargs)
    else:
        import_robotics()
        from gymnasium_robotics.envs.maze.point_maze import PointMazeEnv

        single = PointMazeEnv(**kwargs)
    steps = episode_steps(env)
    return single if steps is None else TimeLimit(single, max_episode_steps=steps)


def arena_of(env: dict) -> tuple[PointArena, MazeGeometry]:
    """The `PointArena` a goal-task config's agents play in, and its maze."""
    maze = MazeGeometry(resolve_map(env["maze"], env.get("maze_map"))[1])
    return PointArena(maze.size, MAZE_SPEED, maze), maze


def make_goal_vector_env(env: dict, num_runs: int) -> GoalVectorEnv:
    """E runs of a goal-task config in lockstep (`GoalVectorEnv`)."""
    arena, maze = arena_of(env)
    envs = [make_goal_env(env) for _ in range(num_runs)]
    return GoalVectorEnv(envs, maze.low, arena, force=env["force"])
