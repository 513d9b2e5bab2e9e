"""What a goal task is, in typed fields: the harness makes one from a config
(`shepherd.harness.envs.goal_task`), and `shepherd.env.goal.pointmaze` builds its envs."""

from __future__ import annotations

from dataclasses import dataclass

from shepherd.env.goal.vector import GOAL_ENVS


@dataclass(frozen=True)
class GoalTask:
    """One goal task, as each of its runs' single envs is built.

    Attributes:
        engine: one of GOAL_ENVS: MuJoCo's PointMaze (the `maze` extra) or the
            pure-numpy point-mass (`shepherd.env.goal.pointmass`).
        maze_map: the map, rows of 1 wall / 0 free / "g" goal / "r" start / "c" both
            (`shepherd.env.goal.mazes.MAZES`' form), already checked.
        reward_type: "sparse" or "dense"; continuing_task, reset_target: PointMaze's own.
        episode_steps: an episode's time limit in steps, None for one life (no limit).
        standard_steps: the map's standard episode length (UMaze 300, Medium 600; a user's
            map 300), what HER's virtual episodes cut a life into.
        lifelong: the lifelong protocol (one life; goals reached per 1,000 steps).
        force: the magnitude of an action's push (1, the full force).
        brake: a sixth discrete action, pushing against the velocity on every axis.
    """

    engine: str
    maze_map: list
    reward_type: str = "sparse"
    continuing_task: bool = True
    reset_target: bool = False
    episode_steps: int | None = None
    standard_steps: int = 300
    lifelong: bool = False
    force: float = 1.0
    brake: bool = False

    def __post_init__(self):
        if self.engine not in GOAL_ENVS:
            raise ValueError(f"engine must be one of {GOAL_ENVS}, got {self.engine!r}")
