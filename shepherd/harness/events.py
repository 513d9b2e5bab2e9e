"""A config's events, read and checked, in step order: `env.events` (the task's) and
`agent.events` (a composition's), as the lifelong layer's typed `Event`s.

Each is a mapping with `step` (the first step, counted from 0, played under the change)
and one change:

- task, WaterWorld: `swap: true` (green and red swap meaning: the creeps are shown in the
  other colour, so a green one costs -1 and a red one pays +1 and clears the round);
  `num_creeps: C` (every board is re-dealt with C creeps; tabular agents only).
- task, goal tasks: `maze_map: [rows]` (another map of the same size switched in: a wall
  opened or closed, the goal or start cells moved).
- agent (kinds shepherd and multi): `add: N` (a Shepherd at resolution N, with optional
  `priority` (1.0), `red_weight` (the composition's) and `silent` (false: it starts fresh
  at the step; true: it has learned from every transition since step 0, unheard)),
  `remove: N`, `priorities: [...]`, any of `green_weight`, `red_weight`, `red_weights`,
  `swap: true` (the agent is told the colours swapped) or `attention: {value: v, box:
  [[lo, ...], [hi, ...]]}` (the Ids whose cell centres lie in the box, in fractions of the
  grid per axis, weigh v times; optional `resolution`: only that Shepherd's).
"""

from __future__ import annotations

import json
import numbers

from shepherd.lifelong.events import (
    Add,
    Attention,
    Change,
    Event,
    MazeMap,
    NumCreeps,
    Priorities,
    Remove,
    Swap,
    Weights,
)

#: task changes by game family, and the agent changes
WATERWORLD_CHANGES = ("swap", "num_creeps")
GOAL_CHANGES = ("maze_map",)
WEIGHT_KEYS = ("green_weight", "red_weight", "red_weights")
AGENT_CHANGES = ("add", "remove", "priorities", "swap", "attention") + WEIGHT_KEYS
ADD_OPTIONS = ("priority", "red_weight", "silent")
ATTENTION_KEYS = ("value", "box", "resolution")
#: kinds whose agents take agent events (the registry's, shepherd.harness.kinds)
EVENTFUL_KINDS = ("shepherd", "multi")


class EventError(ValueError):
    """An event of a config is malformed; the message names it and what is allowed."""


def _step(where: str, item: dict, steps: int | None) -> int:
    step = item.get("step")
    if isinstance(step, bool) or not isinstance(step, numbers.Integral) or step < 1:
        raise EventError(f"{where}.step must be an integer >= 1, got {step!r}")
    if steps is not None and step >= steps:
        raise EventError(
            f"{where}.step {step} is not within the run's {steps} steps (1..{steps - 1})"
        )
    return int(step)


def _one_change(where: str, item: dict, allowed: tuple[str, ...], extra=()) -> str:
    if not isinstance(item, dict):
        raise EventError(f"{where} must be a mapping with step and one change, got {item!r}")
    unknown = sorted(set(item) - {"step", *allowed, *extra})
    if unknown:
        raise EventError(f"{where}: unknown key(s) {unknown}; allowed: step, {', '.join(allowed)}")
    changes = [k for k in allowed if k in item]
    if allowed == AGENT_CHANGES:
        if "add" in item:  # its options (red_weight among them) go with it
            changes = ["add"] + [k for k in changes if k not in ("add", *ADD_OPTIONS)]
        elif changes and set(changes) <= set(WEIGHT_KEYS):
            return "weights"
    if len(changes) != 1:
        raise EventError(
            f"{where} must make one change, one of {', '.join(allowed)}; got {changes or 'none'}"
        )
    return changes[0]


def _number(where: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or value != value:
        raise EventError(f"{where} must be a finite number, got {value!r}")
    if abs(value) == float("inf"):
        raise EventError(f"{where} must be a finite number, got {value!r}")
    return float(value)


def _resolution(where: str, value) -> int:
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < 1:
        raise EventError(f"{where} must be a resolution (an integer >= 1), got {value!r}")
    return int(value)


def _written(item: dict) -> str:
    """The event as written, as canonical JSON (what the stored files keep)."""
    return json.dumps(dict(item), sort_keys=True, separators=(",", ":"))


def task_events(env: dict, steps: int | None = None) -> list[Event]:
    """The checked task events of an env config (its `events`, [] if none), by step.

    Raises EventError naming the bad event, key or value and what is allowed."""
    from shepherd.env.goal.vector import GOAL_ENVS as GOAL_ENV_NAMES

    items = _items("env.events", env.get("events"))
    goal = env.get("name") in GOAL_ENV_NAMES
    allowed = GOAL_CHANGES if goal else WATERWORLD_CHANGES
    events = []
    for i, item in enumerate(items):
        where = f"env.events[{i}]"
        what = _one_change(where, item, allowed)
        step = _step(where, item, steps)
        value = item[what]
        if what == "swap" and value is not True:
            raise EventError(f"{where}.swap must be true (a second swap swaps back), got {value!r}")
        if what == "num_creeps":
            if env.get("name") == "ple":
                raise EventError(
                    f"{where}: num_creeps cannot change in the real PLE's game (use env=waterworld)"
                )
            _resolution(f"{where}.num_creeps", value)
        if what == "maze_map":
            _check_switched_map(where, env, value)
        events.append(Event(step, "task", _task_change(what, value), _written(item)))
    events = sorted(events, key=lambda e: e.step)  # stable: one step keeps the written order
    _one_swap_a_step("env.events", events)
    return events


def _task_change(what: str, value) -> Change:
    """A checked task change's typed form."""
    if what == "swap":
        return Swap()
    if what == "num_creeps":
        return NumCreeps(int(value))
    return MazeMap(tuple(tuple(row) for row in value))


def _one_swap_a_step(key: str, events: list[Event]) -> None:
    """Two swaps on one step cancel: refused (a second swap at a later step swaps back)."""
    steps = [e.step for e in events if e.what == "swap"]
    twice = sorted({s for s in steps if steps.count(s) > 1})
    if twice:
        raise EventError(
            f"{key}: two swaps at step {twice[0]} cancel each other; give one swap a step "
            "(a later swap swaps back)"
        )


def _check_switched_map(where: str, env: dict, value) -> None:
    from shepherd.env.goal.mazes import MAZES, check_map

    try:
        new = check_map(value)
        old = check_map(env["maze_map"]) if env.get("maze_map") else MAZES[env["maze"]]
    except (ValueError, KeyError) as err:
        raise EventError(f"{where}.maze_map: {err}") from None
    shape = (len(old), len(old[0]))
    if (len(new), len(new[0])) != shape:
        raise EventError(
            f"{where}.maze_map must have the run's map size, {shape[0]} rows x {shape[1]} "
            f"columns; got {len(new)} x {len(new[0])}"
        )


def agent_events(spec: dict, steps: int | None = None) -> list[Event]:
    """The checked agent events of a composition's spec (its `events`, [] if none), by step.

    Raises EventError naming the bad event, key or value and what is allowed."""
    items = _items("agent.events", spec.get("events"))
    if items and spec.get("kind") not in EVENTFUL_KINDS:
        raise EventError(
            f"agent.events: kind {spec.get('kind')} takes no agent events; "
            f"kinds {', '.join(EVENTFUL_KINDS)} do"
        )
    events = []
    for i, item in enumerate(items):
        where = f"agent.events[{i}]"
        what = _one_change(where, item, AGENT_CHANGES, extra=ADD_OPTIONS)
        step = _step(where, item, steps)
        stray = sorted(set(item) & {"priority", "silent"}) if what != "add" else []
        if stray:
            raise EventError(f"{where}: {', '.join(stray)} go(es) with add only")
        _check_agent_change(where, what, item, spec)
        events.append(Event(step, "agent", _agent_change(what, item), _written(item)))
    events = sorted(events, key=lambda e: e.step)
    _one_swap_a_step("agent.events", events)
    return events


def _check_agent_change(where: str, what: str, item: dict, spec: dict) -> None:
    multi_only = ("add", "remove", "priorities")
    if what in multi_only and spec.get("kind") != "multi":
        raise EventError(
            f"{where}: {what} needs kind multi (a Multi-Shepherd), not {spec.get('kind')}"
        )
    if what == "add":
        _resolution(f"{where}.add", item["add"])
        for key in ("priority", "red_weight"):
            if key in item:
                _number(f"{where}.{key}", item[key])
        if not isinstance(item.get("silent", False), bool):
            raise EventError(f"{where}.silent must be true or false, got {item['silent']!r}")
    elif what == "remove":
        _resolution(f"{where}.remove", item["remove"])
    elif what == "priorities":
        values = item["priorities"]
        if not isinstance(values, list) or not values:
            raise EventError(f"{where}.priorities must be a list of numbers, got {values!r}")
        for j, v in enumerate(values):
            _number(f"{where}.priorities[{j}]", v)
    elif what == "swap":
        if item["swap"] is not True:
            raise EventError(f"{where}.swap must be true, got {item['swap']!r}")
    elif what == "weights":
        _check_weights(where, item, spec)
    elif what == "attention":
        _check_attention(f"{where}.attention", item["attention"])


def _check_weights(where: str, item: dict, spec: dict) -> None:
    for key in ("green_weight", "red_weight"):
        if key in item:
            _number(f"{where}.{key}", item[key])
    if "red_weights" in item:
        if spec.get("kind") != "multi" or not isinstance(item["red_weights"], list):
            raise EventError(
                f"{where}.red_weights must be a list (kind multi), got {item['red_weights']!r}"
            )
        for j, v in enumerate(item["red_weights"]):
            _number(f"{where}.red_weights[{j}]", v)


def _check_attention(where: str, value) -> None:
    if not isinstance(value, dict) or "value" not in value or "box" not in value:
        raise EventError(f"{where} must be a mapping with value and box, got {value!r}")
    unknown = sorted(set(value) - set(ATTENTION_KEYS))
    if unknown:
        raise EventError(f"{where}: unknown key(s) {unknown}; allowed: {', '.join(ATTENTION_KEYS)}")
    _number(f"{where}.value", value["value"])
    box = value["box"]
    if not (isinstance(box, list) and len(box) == 2 and all(isinstance(c, list) for c in box)):
        raise EventError(
            f"{where}.box must be [[lo, ...], [hi, ...]] in [0, 1] per axis, got {box!r}"
        )
    if len(box[0]) != len(box[1]) or not box[0]:
        raise EventError(f"{where}.box's corners must give one number per axis, got {box!r}")
    for corner in box:
        for x in corner:
            if not 0.0 <= _number(f"{where}.box", x) <= 1.0:
                raise EventError(f"{where}.box's numbers must be in [0, 1], got {box!r}")
    if any(lo > hi for lo, hi in zip(*box)):  # an empty box: no Id would change
        raise EventError(f"{where}.box must give lo <= hi on every axis, got {box!r}")
    if "resolution" in value:
        _resolution(f"{where}.resolution", value["resolution"])


def _agent_change(what: str, item: dict) -> Change:
    """A checked agent change's typed form (numbers as floats, lists as tuples)."""
    floats = lambda values: tuple(float(v) for v in values)  # noqa: E731
    if what == "add":
        red = item.get("red_weight")
        priority, silent = float(item.get("priority", 1.0)), bool(item.get("silent", False))
        return Add(int(item["add"]), priority, None if red is None else float(red), silent)
    if what == "remove":
        return Remove(int(item["remove"]))
    if what == "priorities":
        return Priorities(floats(item["priorities"]))
    if what == "swap":
        return Swap()
    if what == "weights":
        green, red, reds = (item.get(k) for k in WEIGHT_KEYS)
        return Weights(
            None if green is None else float(green),
            None if red is None else float(red),
            None if reds is None else floats(reds),
        )
    attention = item["attention"]
    low, high = attention["box"]
    resolution = attention.get("resolution")
    return Attention(
        float(attention["value"]),
        floats(low),
        floats(high),
        None if resolution is None else int(resolution),
    )


def _items(key: str, items) -> list:
    if items is None:
        return []
    if not isinstance(items, (list, tuple)):
        raise EventError(f"{key} must be a list of events, got {items!r}")
    return list(items)


def run_events(config: dict) -> list[Event]:
    """Every event of a run's config (_run.json's `config`: env, agent, steps), task events
    first on a shared step."""
    steps = config.get("steps")
    events = task_events(config.get("env") or {}, steps) + agent_events(
        config.get("agent") or {}, steps
    )
    return sorted(events, key=lambda e: (e.step, e.scope != "task"))


def event_marks(config: dict) -> list[tuple[int, str]]:
    """(step, label) of every event of a run's config, for figures' vertical markers."""
    return [(e.step, e.label) for e in run_events(config)]
