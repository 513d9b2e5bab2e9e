"""Gymnasium-Robotics' PointMaze (MuJoCo) as a goal task, and the batched envs of a
`GoalTask` (engine pointmaze, or pointmass for the pure-numpy stand-in).

gymnasium-robotics and mujoco are an optional extra (`pip install 'shepherd-rl[maze]'`),
imported on first use only.
"""

from __future__ import annotations

import contextlib
import importlib.util
import io
import os

import numpy as np

from shepherd.env.goal.mazes import MazeGeometry
from shepherd.env.goal.pointmass import BALL_RADIUS
from shepherd.env.goal.task import GoalTask
from shepherd.env.goal.vector import GoalVectorEnv, PointArena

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


def make_goal_env(task: GoalTask):
    """One single env of `task`, with its time limit; the runs' envs differ only by their
    seeds."""
    from gymnasium.wrappers import TimeLimit

    kwargs = dict(
        maze_map=task.maze_map,
        reward_type=task.reward_type,
        continuing_task=task.continuing_task,
        reset_target=task.reset_target,
    )
    if task.engine == "pointmass":
        from shepherd.env.goal.pointmass import PointMassMaze

        single = PointMassMaze(**kwargs)
    else:
        import_robotics()
        from gymnasium_robotics.envs.maze.point_maze import PointMazeEnv

        single = built(PointMazeEnv, **kwargs)
    steps = task.episode_steps
    return single if steps is None else TimeLimit(single, max_episode_steps=steps)


def built(maze_env, *args, **kwargs):
    """A gymnasium-robotics maze env, without the model file it leaves behind: its
    `Maze.make_maze` writes the maze's MuJoCo XML straight into the temp folder (beside
    the temporary directory it makes, not in it) and never removes it, one file per env
    built, and MuJoCo has read it once the env exists."""
    env = maze_env(*args, **kwargs)
    with contextlib.suppress(FileNotFoundError):
        os.unlink(env.tmp_xml_file_path)
    return env


def arena_of(task: GoalTask) -> tuple[PointArena, MazeGeometry]:
    """The `PointArena` the agents of `task` play in, and its maze."""
    maze = MazeGeometry(task.maze_map)
    return PointArena(maze.size, MAZE_SPEED, maze, brake=task.brake), maze


def make_goal_vector_env(task: GoalTask, num_runs: int) -> GoalVectorEnv:
    """E runs of `task` in lockstep (`GoalVectorEnv`)."""
    arena, maze = arena_of(task)
    envs = [make_goal_env(task) for _ in range(num_runs)]
    return GoalVectorEnv(
        envs, maze.low, arena, force=task.force, switch=switch_map, observation_of=observation
    )


def switch_map(env, maze_map) -> bool:
    """Switch one goal env (as `make_goal_env` gives it, PointMassMaze or PointMaze,
    possibly in a TimeLimit) to `maze_map`, a map of the same rows x columns; True if the
    episode restarted.

    - The ball keeps its position and velocity unless it now overlaps a new wall (its cell
      became one, or one is within its 0.1 m radius; an old wall, which MuJoCo's soft
      contacts let it dent by a few mm, does not count): then the episode restarts as
      `env.reset()` would (a new goal, then a new start, from the new map, by the env's own
      random stream, not reseeded; the TimeLimit's count starts again) and this is True.
    - Otherwise the goal stays if its cell is still one goals are drawn in (a goal cell of
      the new map, or any free cell if it marks none); else a new one is drawn as PointMaze
      draws goals (a goal cell's centre, +-0.25 m noise), by the env's own stream.
    - From then on walls, goal draws, rewards and the observation follow the new map.
      MuJoCo's walls are compiled into its model: PointMaze's is rebuilt for the new map
      and the ball's state (qpos, qvel, warm start, time) carried over.
    """
    maze, maps = MazeGeometry(maze_map), _maps_of(env.unwrapped)
    old = maps.walls()
    if maze.walls.shape != old.shape:
        raise ValueError(f"maze_map must have {old.shape} rows x columns, got {maze.walls.shape}")
    maps.set_maze(maze)
    if maze.touches_wall(maps.ball(), BALL_RADIUS, among=maze.walls & ~old):
        env.reset()
        return True
    if not maze.draws_goals_at(env.unwrapped.goal):
        maps.draw_goal()
    return False


def observation(env) -> dict:
    """One goal env's current observation dict (as its last reset or step gave it, with
    any switch since), without stepping."""
    return _maps_of(env.unwrapped).observation()


def _maps_of(base):
    """What switch_map needs of a base env, for MuJoCo's PointMaze or PointMassMaze."""
    return _MuJoCoMaze(base) if hasattr(base, "point_env") else _PointMassMaze(base)


class _PointMassMaze:
    def __init__(self, base):
        self.base = base

    def walls(self) -> np.ndarray:
        return self.base.maze.walls

    def ball(self) -> np.ndarray:
        return self.base.position

    def set_maze(self, maze: MazeGeometry):
        self.base.maze = maze

    def draw_goal(self):
        self.base.goal = self.base.draw_goal()

    def observation(self) -> dict:
        return self.base.observation()


class _MuJoCoMaze:
    def __init__(self, base):
        self.base = base

    def walls(self) -> np.ndarray:
        return np.array([[cell == 1 for cell in row] for row in self.base.maze.maze_map])

    def ball(self) -> np.ndarray:
        return self.base.point_env.data.qpos[:2]

    def set_maze(self, maze: MazeGeometry):
        """Build PointMaze anew for the map (its walls are bodies of the compiled model),
        and move the new model, its maze and the old ball state into this env."""
        base = self.base
        args = (maze.map, *base._ezpickle_args[1:])  # PointMazeEnv's: maze_map first
        fresh = built(type(base), *args, **base._ezpickle_kwargs)
        old, new = base.point_env, fresh.point_env
        for name in ("ctrl", "qacc_warmstart"):  # what mj_step reads besides qpos, qvel
            getattr(new.data, name)[:] = getattr(old.data, name)
        new.data.time, new.init_qpos[:] = old.data.time, old.init_qpos
        new.set_state(old.data.qpos, old.data.qvel)
        new._np_random, new._np_random_seed = old._np_random, old._np_random_seed  # no reseed
        base.maze, base.tmp_xml_file_path, base.point_env = fresh.maze, fresh.tmp_xml_file_path, new
        base._model_names, base.target_site_id = fresh._model_names, fresh.target_site_id
        base._ezpickle_args = args  # a copy (pickle, deepcopy) is built with the new map
        base.update_target_site_pos()
        old.close()

    def draw_goal(self):
        base = self.base
        base.goal = base.add_xy_position_noise(base.generate_target_goal())
        base.update_target_site_pos()

    def observation(self) -> dict:
        return self.base._get_obs(self.base.point_env._get_obs()[0])
