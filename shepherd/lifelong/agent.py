"""Agent events applied at their steps: a Multi-Shepherd gaining or losing a Shepherd, its
priorities, creep weights or attention changed, or the agent told the colours swapped."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from shepherd.agents.base import Agent
from shepherd.lifelong.events import Add, Attention, Event, Priorities, Remove, Swap, Weights
from shepherd.lifelong.task import Schedule


class ScheduledAgent(Agent):
    """`agent` whose make-up changes at its events' steps; otherwise `agent` itself.

    An event at step s is applied before the agent acts at step s. Shepherds that an event
    adds `silent` are made here, at step 0, and learn unheard in the Multi-Shepherd until
    their step.

    Args:
        agent: the outermost agent (a HeldActions or a GoalKindWeights over the core, or
            the core itself): what acts and learns.
        core: the Shepherd or MultiShepherd inside it.
        events: the composition's agent events (`shepherd.harness.events.agent_events`).
        make_shepherd: callable(resolution, red_weight or None) -> a fresh Shepherd of the
            composition's settings for the core's runs.
        weights: the GoalKindWeights layer, if any (events `swap` need one).
    """

    def __init__(
        self,
        agent: Agent,
        core,
        events: list[Event],
        make_shepherd: Callable,
        weights=None,
    ):
        self.agent, self.core, self.weights = agent, core, weights
        self.schedule = Schedule(events)
        self.make_shepherd = make_shepherd
        self.num_runs = agent.num_runs
        self._silent: dict[int, object] = {}  # id of an add event -> its silent Shepherd
        for event in self.schedule.events:
            add = event.change
            if isinstance(add, Add) and add.silent:
                shepherd = make_shepherd(add.resolution, add.red_weight)
                core.add(shepherd, add.priority, silent=True)
                self._silent[id(event)] = shepherd

    def __getattr__(self, name):
        return getattr(self.__dict__["agent"], name)

    def act(self, obs) -> np.ndarray:
        for event in self.schedule.due():
            self._apply(event)
        self.schedule.t += 1
        return self.agent.act(obs)

    def learn(self, obs, actions, rewards, next_obs, valid=None) -> None:
        self.agent.learn(obs, actions, rewards, next_obs, valid)

    def observe(self, rewards, good, bad, reset) -> None:
        self.agent.observe(rewards, good, bad, reset)

    def _apply(self, event: Event) -> None:
        change, core = event.change, self.core
        if isinstance(change, Add):
            if id(event) in self._silent:
                core.listen(self._silent[id(event)], change.priority)
            else:
                shepherd = self.make_shepherd(change.resolution, change.red_weight)
                core.add(shepherd, change.priority)
        elif isinstance(change, Remove):
            core.remove(resolution_index(core, change.resolution))
        elif isinstance(change, Priorities):
            set_priorities(core, change.values)
        elif isinstance(change, Weights):
            set_weights(core, change)
        elif isinstance(change, Swap):
            self.weights.tell_swap()
        elif isinstance(change, Attention):
            set_attention(core, change)


def members(core) -> list:
    """The Shepherds listened to: a MultiShepherd's, or a Shepherd itself."""
    return list(getattr(core, "shepherds", [core]))


def resolution_index(core, resolution: int) -> int:
    """The index of the first member Shepherd of `resolution`; ValueError if none."""
    for i, shepherd in enumerate(core.shepherds):
        if shepherd.resolution == resolution:
            return i
    have = [s.resolution for s in core.shepherds]
    raise ValueError(f"remove: no Shepherd of resolution {resolution} (members: {have})")


def set_priorities(core, priorities: tuple[float, ...]) -> None:
    if len(priorities) != len(core.shepherds):
        raise ValueError(f"priorities: {len(priorities)} given for {len(core.shepherds)} Shepherds")
    core.priorities = [float(p) for p in priorities]
    core._restack()


def set_weights(core, weights: Weights) -> None:
    """green / red weight on every member, `reds` one per member in order."""
    shepherds = members(core)
    reds = weights.reds
    if reds is not None and len(reds) != len(shepherds):
        raise ValueError(f"red_weights: {len(reds)} given for {len(shepherds)} Shepherds")
    for i, shepherd in enumerate(shepherds):
        if weights.green is not None:
            shepherd.green_weight = float(weights.green)
        if weights.red is not None:
            shepherd.red_weight = float(weights.red)
        if reds is not None:
            shepherd.red_weight = float(reds[i])


def set_attention(core, attention: Attention) -> None:
    """Multiply by `value` the attention of the Ids whose cell centres lie in the box (in
    fractions of the grid per axis), on every member or the one of `resolution`."""
    low, high = (np.asarray(corner, np.float64) for corner in (attention.low, attention.high))
    for shepherd in members(core):
        if attention.resolution not in (None, shepherd.resolution):
            continue
        grid = shepherd.grid
        if len(low) != grid.dims:
            raise ValueError(f"attention.box gives {len(low)} axes; the game has {grid.dims}")
        where = (grid.centres() - grid.low) / (grid.high - grid.low)  # (K, D) in [0, 1]
        inside = np.all((where >= low) & (where <= high), axis=1)
        current = np.ones(grid.num_cells) if shepherd.attention is None else shepherd.attention
        shepherd.attention = np.where(inside, current * attention.value, current)
