"""Task events applied to the game at their steps: a vector env for the lockstep runs and
a single-env wrapper for the deep baselines, both with the same rules.

An event at step s changes the game from step s on: it is applied at the start of the
s-th call to `step`, before that step's action is played, so rows 0..s-1 of a run are
those of the same run without events. What each change does:

- `swap`: green and red swap meaning. The game itself is untouched (PLE's rules, to the
  bit): its creeps are shown in the other colour, so a creep shown green is one the game
  scores -1 and a creep shown red pays +1 and clearing them pays the win bonus. The step's
  catches (info green, red) are counted by the colours shown. A second swap swaps back.
- `num_creeps`: every board is dealt afresh with that many creeps, the random streams
  continuing (`WaterWorldVectorEnv.change_creeps`); the step is marked re-dealt.
- `maze_map`: the goal task's map is switched (`shepherd.env.goal.pointmaze.switch_map`); runs
  whose point fell inside a new wall restart, and their step is marked re-dealt.
"""

from __future__ import annotations

import gymnasium
import numpy as np

from shepherd.lifelong.events import Event, MazeMap, NumCreeps, Swap


def flip_colours(obs: np.ndarray, dims: int) -> None:
    """Flip WaterWorld observations' is_good flags in place: (E, obs) or (obs,)."""
    flags = obs[..., 2 * dims :: 1 + dims]
    flags[...] = 1.0 - flags


class Schedule:
    """A run's events in step order and where the run is in them; `swapped` follows the
    task's swaps as they fall due."""

    def __init__(self, events: list[Event]):
        self.events = sorted(events, key=lambda e: e.step)
        self.t = 0  # steps played (or acted, for an agent's schedule)
        self.swapped = False
        self._next = 0

    def due(self) -> list[Event]:
        """The events that take effect at the step about to be played (a task swap is
        applied here: it only flips `swapped`)."""
        start = self._next
        while self._next < len(self.events) and self.events[self._next].step <= self.t:
            self._next += 1
        due = self.events[start : self._next]
        for event in due:
            if isinstance(event.change, Swap) and event.scope == "task":
                self.swapped = not self.swapped
        return due


class ScheduledVectorEnv:
    """A continuous vector env (WaterWorld's, PLE's or a goal task's) whose task changes
    at its events' steps; otherwise the env itself (`inner`)."""

    continuous = True

    def __init__(self, env, events: list[Event]):
        self.inner, self.schedule = env, Schedule(events)
        self.num_envs = env.num_envs
        self._dims = getattr(getattr(env, "rules", None), "dims", 2)

    def __getattr__(self, name):  # view, events, rules, arena, ...: the inner env's
        return getattr(self.__dict__["inner"], name)

    def reset(self, *, seed=None, options=None):
        obs, info = self.inner.reset(seed=seed, options=options)
        return self._seen(obs, info)

    def step(self, actions):
        restarted = np.zeros(self.num_envs, bool)
        for event in self.schedule.due():
            restarted |= self._apply(event)
        obs, reward, terminated, truncated, info = self.inner.step(actions)
        self.schedule.t += 1
        if restarted.any():
            info = {**info, "redealt": np.asarray(info["redealt"]) | restarted}
        obs, info = self._seen(obs, info)
        return obs, reward, terminated, truncated, info

    def _apply(self, event: Event) -> np.ndarray:
        """Apply one event; (E,) bool where it restarted a run."""
        if isinstance(event.change, Swap):  # the schedule flipped `swapped`
            return np.zeros(self.num_envs, bool)
        if isinstance(event.change, NumCreeps):
            self.inner.change_creeps(event.change.count)
            return np.ones(self.num_envs, bool)
        if isinstance(event.change, MazeMap):
            return np.asarray(self.inner.switch_map(event.change.rows), bool)
        raise ValueError(f"no task change {event.what!r}")  # the harness refuses it first

    def _seen(self, obs, info):
        return seen(obs, info, self.schedule.swapped, self._dims)


def seen(obs, info: dict, swapped: bool, dims: int):
    """A WaterWorld step's observation and info as the agents see them: as they are, or
    with the colours swapped (the flags flipped in a copy; green and red catches swapped,
    and info's creeps a view of the copy)."""
    if not swapped:
        return obs, info
    obs = np.array(obs)
    flip_colours(obs, dims)
    creeps = obs[..., 2 * dims :].reshape(*obs.shape[:-1], -1, 1 + dims)
    info = {**info, "green": info.get("red", 0), "red": info.get("green", 0), "creeps": creeps}
    return obs, info


class ScheduledEnv(gymnasium.Wrapper):
    """One env (WaterWorld, or a goal task's) whose task changes at its events' steps, for
    the deep baselines, which step one env each; the same rules as ScheduledVectorEnv.
    A run restarted by a map switch simply continues from its new start (sb3 does not
    see a restart; the transition is one jump)."""

    def __init__(self, env: gymnasium.Env, events: list[Event]):
        super().__init__(env)
        self.schedule = Schedule(events)
        self._dims = getattr(getattr(env.unwrapped, "rules", None), "dims", 2)

    def reset(self, *, seed=None, options=None):
        obs, info = self.env.reset(seed=seed, options=options)
        return self._seen(obs, info)

    def step(self, action):
        restarted = False
        for event in self.schedule.due():
            if isinstance(event.change, MazeMap):
                from shepherd.env.goal.pointmaze import switch_map

                restarted |= bool(switch_map(self.env, event.change.rows))
            elif not isinstance(event.change, Swap):  # the schedule flipped `swapped`
                raise ValueError(f"task change {event.what!r} is not open to one-env runs")
        obs, reward, terminated, truncated, info = self.env.step(action)
        self.schedule.t += 1
        if restarted:
            info = {**info, "redealt": True}
        obs, info = self._seen(obs, info)
        return obs, reward, terminated, truncated, info

    def _seen(self, obs, info):
        return seen(obs, info, self.schedule.swapped, self._dims)
