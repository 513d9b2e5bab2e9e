"""Agent events applied at their steps: a Multi-Shepherd gaining or losing a Shepherd, its
priorities, creep weights or attention changed, or the agent told the colours swapped."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from shepherd.agents.base import Agent
from shepherd.lifelong.events import Event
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
        events: the composition's agent events (`shepherd.lifelong.events.agent_events`).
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
            if event.what == "add" and event.spec.get("silent"):
                shepherd = make_shepherd(event.spec["add"], event.spec.get("red_weight"))
                core.add(shepherd, event.spec.get("priority", 1.0), silent=True)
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
        spec, core = event.spec, self.core
        if event.what == "add":
            priority = spec.get("priority", 1.0)
            if id(event) in self._silent:
                core.listen(self._silent[id(event)], priority)
            else:
                core.add(self.make_shepherd(spec["add"], spec.get("red_weight")), priority)
        elif event.what == "remove":
            core.remove(resolution_index(core, spec["remove"]))
        elif event.what == "priorities":
            set_priorities(core, spec["priorities"])
        elif event.what == "weights":
            set_weights(core, spec)
        elif event.what == "swap":
            self.weights.tell_swap()
        elif event.what == "attention":
            set_attention(core, spec["attention"])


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


def set_priorities(core, priorities: list[float]) -> None:
    if len(priorities) != len(core.shepherds):
        raise ValueError(f"priorities: {len(priorities)} given for {len(core.shepherds)} Shepherds")
    core.priorities = [float(p) for p in priorities]
    core._restack()


def set_weights(core, spec: dict) -> None:
    """green_weight / red_weight on every member, red_weights one per member in order."""
    shepherds = members(core)
    reds = spec.get("red_weights")
    if reds is not None and len(reds) != len(shepherds):
        raise ValueError(f"red_weights: {len(reds)} given for {len(shepherds)} Shepherds")
    for i, shepherd in enumerate(shepherds):
        if "green_weight" in spec:
            shepherd.green_weight = float(spec["green_weight"])
        if "red_weight" in spec:
            shepherd.red_weight = float(spec["red_weight"])
        if reds is not None:
            shepherd.red_weight = float(reds[i])


def set_attention(core, attention: dict) -> None:
    """Multiply by `value` the attention of the Ids whose cell centres lie in the box (in
    fractions of the grid per axis), on every member or the one of `resolution`."""
    low, high = (np.asarray(corner, np.float64) for corner in attention["box"])
    for shepherd in members(core):
        if attention.get("resolution", shepherd.resolution) != shepherd.resolution:
            continue
        grid = shepherd.grid
        if len(low) != grid.dims:
            raise ValueError(f"attention.box gives {len(low)} axes; the game has {grid.dims}")
        where = (grid.centres() - grid.low) / (grid.high - grid.low)  # (K, D) in [0, 1]
        inside = np.all((where >= low) & (where <= high), axis=1)
        current = np.ones(grid.num_cells) if shepherd.attention is None else shepherd.attention
        shepherd.attention = np.where(inside, current * attention["value"], current)


def check_plan(spec: dict, events: list[Event], dims: int | None = None) -> None:
    """Replay the events on the composition's resolutions: ValueError naming the first
    event that cannot apply (removing a resolution not there, priorities or red_weights
    of the wrong length, the last Shepherd removed, an attention box of other than `dims`
    axes, the game's (None: not checked), or for a resolution that is no member)."""
    have = list(spec.get("resolutions") or [])
    if spec.get("kind") == "shepherd":
        have = have[:1]
    for event in events:
        s, where = event.spec, f"agent.events (step {event.step}, {event.what})"
        if event.what == "add":
            have.append(s["add"])
        elif event.what == "remove":
            if s["remove"] not in have:
                raise ValueError(
                    f"{where}: no Shepherd of resolution {s['remove']} (members: {have})"
                )
            if len(have) == 1:
                raise ValueError(f"{where}: cannot remove the last Shepherd")
            have.remove(s["remove"])
        elif event.what == "attention":
            axes = len(s["attention"]["box"][0])
            if dims is not None and axes != dims:
                raise ValueError(
                    f"{where}: attention.box's corners give {axes} number(s); the game has "
                    f"{dims} axes, one number each"
                )
            resolution = s["attention"].get("resolution")
            if resolution is not None and resolution not in have:
                raise ValueError(
                    f"{where}: attention.resolution {resolution} is no member at its step "
                    f"(members: {have})"
                )
        for key in ("priorities", "red_weights"):
            if key in s and len(s[key]) != len(have):
                raise ValueError(
                    f"{where}: {key} gives {len(s[key])} numbers for {len(have)} Shepherds {have}"
                )
