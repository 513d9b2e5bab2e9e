"""Goal tasks: a controlled point and one goal in a bounded box, as Gymnasium's goal envs
give them (PointMaze's dict observations), played in lockstep by shepherd's agents.

Any single Gymnasium env whose observation is a dict with `observation` = [position (D),
velocity (D), ...] and `desired_goal` (D,), whose action is a (D,) force in [-1, 1]^D and
whose info has `success`, is played by `GoalVectorEnv`: E copies stepped together, the
agents' discrete actions mapped to forces, each episode restarted when it ends, and the
step's events (goal reached, success, episode restart) in the info that
`shepherd.harness.runner.run_batch` reads. docs/maze.md ("Bring your own environment")
shows what a user writes for another env.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from shepherd.env.actions import AxisActions, thrust
from shepherd.env.goal.mazes import MazeGeometry
from shepherd.env.view import StepEvents, WorldView

#: The env names (config `env.name`) that are goal tasks: their steps files have the
#: goal columns (`shepherd.harness.store.GOAL_SCHEMA`).
GOAL_ENVS = ("pointmaze", "pointmass")

#: PointMaze's success radius (m): the task is solved while the ball's centre is within
#: this distance of the goal.
GOAL_RADIUS = 0.45


@dataclass(frozen=True)
class PointArena(AxisActions):
    """What an agent knows of a goal task's space: the box its view's positions span.

    It answers what agents ask of WaterWorld's `Rules` (dims, num_actions, player_max,
    speed, thrust, size), so a Shepherd's grid spans the box [0, size] per axis, the view
    having moved the box's lower corner to the origin (`GoalVectorEnv.view`).

    Attributes:
        size: (D,) the box's extent per axis (PointMaze: the map's width and height, walls
            included), in the env's units.
        speed: a velocity unit; a Shepherd's default velocity bins span +-3 speed
            (PointMaze: 5/3 m/s, so +-5 m/s, the ball's speed limit).
        maze: the `shepherd.env.goal.mazes.MazeGeometry` of a maze task, None otherwise; only
            the scripted controller reads it (learners are not told where the walls are).
        brake: one more action, 2D + 1, that pushes against the point's velocity on every
            axis (`forces`); False: the 2D + 1 actions of WaterWorld's set.
    """

    size: tuple[float, ...]
    speed: float
    maze: object = field(default=None, compare=False, repr=False)
    brake: bool = False

    @property
    def dims(self) -> int:
        return len(self.size)

    @property
    def num_actions(self) -> int:
        """A = 2D + 1 (a push each way per axis, then none), + 1 with `brake`."""
        return 2 * self.dims + 1 + int(self.brake)

    @property
    def action_names(self) -> tuple[str, ...]:
        return super().action_names + (("brake",) if self.brake else ())

    @property
    def player_max(self) -> np.ndarray:
        """(D,) the upper corner of the box the point's (shifted) position lies in."""
        return np.array(self.size, float)


def forces(actions: np.ndarray, dims: int = 2, force: float = 1.0, velocity=None) -> np.ndarray:
    """(E,) discrete actions -> (E, D) continuous forces: action a pushes with `force` along
    one axis, as WaterWorld's thrust table says (D = 2: 0 is -y, 1 is -x, 2 is +x, 3 is +y,
    4 is no force), in the env's own coordinates. With `velocity` (E, D), the brake action
    2D + 1 pushes with `force` against the velocity on every axis (none on an axis at rest):
    bang-bang braking, which stops the point within a push's velocity step and then holds
    it there, reversing a step's worth of speed at most."""
    actions = np.asarray(actions, np.intp)
    table = thrust(dims)
    if velocity is None:
        return force * table[actions]
    braking = actions == 2 * dims + 1
    push = table[np.where(braking, 2 * dims, actions)]  # the brake's row: none, then below
    push[braking] = -np.sign(np.asarray(velocity, np.float64)[braking])
    return force * push


class GoalVectorEnv:
    """E single goal envs stepped in lockstep, for shepherd's lockstep agents.

    Observations are the envs' dicts stacked: each key an (E, ...) float64 array. `step`
    takes (E,) discrete actions (`forces`), restarts every episode that ended (terminated
    or truncated), and returns the observations after restarts, as WaterWorld's
    continuous play does after a re-deal. Its info holds, per run:

    - "green": (E,) int8, 1 where the point entered the goal region on this step (a goal
      reached; with the goal re-drawn on reaching it, every goal counts once);
    - "red": (E,) int8, zeros (a goal task has no bad goals);
    - "redealt": (E,) bool, the episode ended on this step and a new one began, so the
      returned observation is not the action's consequence;
    - "success": (E,) bool, the env's info["success"] after the action (before a restart).

    Args:
        envs: E Gymnasium envs as the module says; episode lengths are theirs (a TimeLimit
            wrapper), and none means one life.
        low: (D,) the lower corner of the box the point moves in; the view subtracts it.
        arena: the box's `PointArena`.
        force: the magnitude of an action's force (1: the action space's full force).
        view_of: optional callable(stacked obs) -> (point (E, D), velocity (E, D), goal
            (E, D)) for envs whose observation is laid out otherwise.
        switch: optional callable(env, maze_map) -> bool, switching one env's maze map
            (`shepherd.env.goal.pointmaze.switch_map`); needed by `switch_map` only.
        observation_of: optional callable(env) -> its current observation dict, read after
            a switch (`shepherd.env.goal.pointmaze.observation`).
    """

    continuous = True  # restarts episodes by itself, as run_batch needs

    def __init__(
        self,
        envs: Sequence,
        low,
        arena: PointArena,
        force: float = 1.0,
        view_of: Callable | None = None,
        switch: Callable | None = None,
        observation_of: Callable | None = None,
    ):
        self.envs, self.arena, self.force = list(envs), arena, float(force)
        self.low = np.asarray(low, np.float64)
        self.num_envs = len(self.envs)
        self.dims = arena.dims
        self._view_of = view_of or self._default_view
        self._switch, self._observation_of = switch, observation_of
        self._inside = np.zeros(self.num_envs, bool)  # within the goal region last step
        self._last: list[dict] = []  # each env's latest observation, for observe()

    def reset(self, *, seed=None, options=None):
        """Start every run's first episode; seed: E ints (run e's env is seeded with
        seed[e] once, here; later episodes continue its stream) or None."""
        seeds = [None] * self.num_envs if seed is None else [int(s) for s in seed]
        if len(seeds) != self.num_envs:
            raise ValueError(f"reset needs {self.num_envs} seeds, got {len(seeds)}")
        pairs = [env.reset(seed=s, options=options) for env, s in zip(self.envs, seeds)]
        self._inside = np.array([bool(info.get("success", False)) for _, info in pairs])
        self._last = [obs for obs, _ in pairs]
        return self._stack(self._last), {"success": self._inside.copy()}

    def step(self, actions):
        velocity = self._view_of(self.observe())[1] if self.arena.brake else None
        push = forces(actions, self.dims, self.force, velocity)
        e = self.num_envs
        reward, terminated, truncated = np.zeros(e), np.zeros(e, bool), np.zeros(e, bool)
        success, restarted = np.zeros(e, bool), np.zeros(e, bool)
        inside, observations = success.copy(), []
        for i, env in enumerate(self.envs):
            obs, reward[i], terminated[i], truncated[i], info = env.step(push[i])
            success[i] = inside[i] = info["success"]
            if terminated[i] or truncated[i]:
                obs, info = env.reset()
                restarted[i], inside[i] = True, info.get("success", False)
            observations.append(obs)
        green = success & ~self._inside
        self._inside, self._last = inside, observations
        info = {
            "green": green.astype(np.int8),
            "red": np.zeros(e, np.int8),
            "redealt": restarted,
            "success": success,
        }
        return self._stack(observations), reward, terminated, truncated, info

    def observe(self) -> dict:
        """The stacked observations of the latest reset or step, with any map switch since:
        what the agents see next, without stepping."""
        if not self._last:
            raise RuntimeError("observe() needs a reset first")
        return self._stack(self._last)

    def switch_map(self, maze_map) -> np.ndarray:
        """(E,) bool, the runs whose episode restarted: switch every env to `maze_map` (a
        map of the same size; `shepherd.env.goal.pointmaze.switch_map` says what changes), and
        `arena.maze` with them, so a scripted controller built from `arena` and a later
        `observe()` see the new map. As after a reset, a point the switch leaves within the
        goal region has not reached it (no "green" until it leaves and enters again)."""
        if self._switch is None or self._observation_of is None:
            raise TypeError("this GoalVectorEnv was built without switch and observation_of")
        restarted = np.array([self._switch(env, maze_map) for env in self.envs], bool)
        self.arena = replace(self.arena, maze=MazeGeometry(maze_map))
        self._last = [self._observation_of(env) for env in self.envs]
        point, _, goal = self._view_of(self.observe())
        self._inside = np.linalg.norm(point - goal, axis=1) <= GOAL_RADIUS
        return restarted

    def view(self, obs: dict) -> WorldView:
        """Stacked observations -> the `WorldView` agents read: the point, and one good
        goal, both shifted so the box's lower corner is the origin."""
        point, velocity, goal = self._view_of(obs)
        return WorldView(
            point - self.low,
            velocity,
            (goal - self.low)[:, None],
            np.ones((len(point), 1), bool),
        )

    @staticmethod
    def events(info: dict) -> StepEvents:
        return StepEvents.from_info(info)

    def _default_view(self, obs: dict):
        state, d = obs["observation"], self.dims
        return state[:, :d], state[:, d : 2 * d], obs["desired_goal"]

    @staticmethod
    def _stack(observations: list[dict]) -> dict:
        return {k: np.stack([o[k] for o in observations]) for k in observations[0]}

    def close(self):
        for env in self.envs:
            env.close()
