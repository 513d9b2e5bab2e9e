"""A tiny pure-numpy point-mass maze with PointMaze's interface, for tests and as the
smallest example of a goal env shepherd plays (docs/maze.md, "Bring your own environment").

It is not MuJoCo's PointMaze: the ball (radius 0.1 m, 4.19 kg, PointMaze's sphere) is
pushed by 100 N per unit of action, loses 1 N per m/s to damping, its speed is clipped to
5 m/s per axis before each step (PointMaze's limits), and it moves by explicit Euler steps
of 0.01 s; a move that would overlap a wall cell is cancelled on that axis, and that
velocity component zeroed (no bounce, no friction). Goals and starts are drawn as
PointMaze draws them: a goal cell, then a start cell more than 0.5 m away, each with
uniform noise of +-0.25 m per axis.
"""

from __future__ import annotations

import gymnasium
import numpy as np
from gymnasium import spaces

from shepherd.env.goal.mazes import MAZES, MazeGeometry
from shepherd.env.goal.vector import GOAL_RADIUS

BALL_RADIUS, BALL_MASS, GEAR, DAMPING, DT, MAX_SPEED = 0.1, 4.19, 100.0, 1.0, 0.01, 5.0


class PointMassMaze(gymnasium.Env):
    """PointMaze's observation dict, action box, rewards and info, in plain numpy.

    Args:
        maze_map: a map (`shepherd.env.goal.mazes`); default UMaze.
        reward_type: "sparse" (1 within GOAL_RADIUS of the goal, else 0) or "dense"
            (exp(-distance)).
        continuing_task: if False, an episode terminates when the goal is reached.
        reset_target: with continuing_task, a reached goal is re-drawn at once.
        max_episode_steps: truncate episodes after this many steps (None: never).
    """

    metadata = {"render_modes": []}

    def __init__(
        self,
        maze_map=None,
        reward_type: str = "sparse",
        continuing_task: bool = True,
        reset_target: bool = False,
        max_episode_steps: int | None = None,
    ):
        self.maze = MazeGeometry(MAZES["UMaze"] if maze_map is None else maze_map)
        if reward_type not in ("sparse", "dense"):
            raise ValueError(f"reward_type must be sparse or dense, got {reward_type!r}")
        self.reward_type, self.max_episode_steps = reward_type, max_episode_steps
        self.continuing_task, self.reset_target = bool(continuing_task), bool(reset_target)
        box = spaces.Box(-np.inf, np.inf, shape=(2,), dtype=np.float64)
        self.observation_space = spaces.Dict(
            {
                "observation": spaces.Box(-np.inf, np.inf, shape=(4,), dtype=np.float64),
                "achieved_goal": box,
                "desired_goal": box,
            }
        )
        self.action_space = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
        self.position, self.velocity = np.zeros(2), np.zeros(2)
        self.goal, self._steps = np.zeros(2), 0

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.goal = self.draw_goal()
        start = self.goal
        while np.linalg.norm(start - self.goal) <= 0.5:
            start = self.maze.cell_centre(self._draw(self.maze.start_cells))
        self.position, self.velocity = self._noisy_xy(start), np.zeros(2)
        self._steps = 0
        return self.observation(), {"success": self._distance() <= GOAL_RADIUS}

    def step(self, action):
        force = np.clip(np.asarray(action, np.float64), -1.0, 1.0) * GEAR
        v = np.clip(self.velocity, -MAX_SPEED, MAX_SPEED)
        v = v + DT * (force - DAMPING * v) / BALL_MASS
        for axis in range(2):  # cancel a move into a wall, per axis
            moved = self.position.copy()
            moved[axis] += DT * v[axis]
            if self._hits_wall(moved):
                v[axis] = 0.0
            else:
                self.position = moved
        self.velocity = v
        self._steps += 1
        distance = self._distance()
        success = bool(distance <= GOAL_RADIUS)
        reward = float(success) if self.reward_type == "sparse" else np.exp(-distance)
        terminated = success and not self.continuing_task
        obs = self.observation()  # the goal as it was, as PointMaze's observation has it
        if success and self.continuing_task and self.reset_target:
            while self._distance() <= GOAL_RADIUS:
                self.goal = self.draw_goal()
        truncated = self.max_episode_steps is not None and self._steps >= self.max_episode_steps
        return obs, float(reward), terminated, bool(truncated), {"success": success}

    def compute_reward(self, achieved_goal, desired_goal, info=None) -> np.ndarray:
        """(B,) rewards of (B, 2) achieved and desired goals, as PointMaze's (what Hindsight
        Experience Replay calls to score a relabelled goal)."""
        distance = np.linalg.norm(np.asarray(achieved_goal) - desired_goal, axis=-1)
        if self.reward_type == "sparse":
            return (distance <= GOAL_RADIUS).astype(np.float64)
        return np.exp(-distance)

    def draw_goal(self) -> np.ndarray:
        """(2,) a new goal, as PointMaze draws it: a goal cell's centre plus noise."""
        return self._noisy(self._draw(self.maze.goal_cells))

    def _draw(self, cells: np.ndarray) -> np.ndarray:
        return cells[self.np_random.integers(len(cells))]

    def _noisy(self, cell) -> np.ndarray:
        return self._noisy_xy(self.maze.cell_centre(cell))

    def _noisy_xy(self, xy) -> np.ndarray:
        return xy + self.np_random.uniform(-0.25, 0.25, size=2)

    def _distance(self) -> float:
        return float(np.linalg.norm(self.position - self.goal))

    def _hits_wall(self, xy: np.ndarray) -> bool:
        """Whether the ball at xy overlaps a wall cell."""
        return self.maze.touches_wall(xy, BALL_RADIUS)

    def observation(self) -> dict:
        """The current observation dict, as reset and step return it."""
        return {
            "observation": np.concatenate([self.position, self.velocity]),
            "achieved_goal": self.position.copy(),
            "desired_goal": self.goal.copy(),
        }
