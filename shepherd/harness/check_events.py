"""The checks of a composition's events (shepherd/harness/events.py): its agent events
and goal-kind weights, and the task events it must play (its kind's `Kind.check_tasks`)."""

from __future__ import annotations

from shepherd.checks import share
from shepherd.harness.check_common import one_of
from shepherd.harness.check_env import check_creeps
from shepherd.harness.kinds import KINDS
from shepherd.harness.schema import GOAL_ENV_NAMES, ConfigError
from shepherd.lifelong.events import Add, Attention, Event, NumCreeps, Priorities, Remove, Weights


def check_events(spec: dict, cfg: dict) -> None:
    """A composition's agent events and `weights`, and the task events it must play;
    ConfigError naming the bad event or key."""
    from shepherd.harness.events import agent_events, task_events
    from shepherd.harness.factory import world_of
    from shepherd.lifelong.weights import relabels

    env, where = cfg["env"], f"(composition {spec['name']})"
    try:
        tasks = task_events(env, cfg["steps"])
        events = agent_events(spec, cfg["steps"])
        check_plan(spec, events, world_of(env).dims)
    except ValueError as err:  # EventError among them
        raise ConfigError(f"{err} {where}") from None
    _check_weights(spec, where)
    if relabels(spec.get("weights") == "learned", events) and env["name"] in GOAL_ENV_NAMES:
        raise ConfigError(
            f"agent.weights learned and agent swap events {where} read WaterWorld's two "
            f"creep kinds; a goal task (env.name={env['name']}) has one"
        )
    for event in (e for e in tasks if isinstance(e.change, NumCreeps)):
        check_creeps(f"env.events (step {event.step}) num_creeps", event.change.count)
    check_tasks = KINDS[spec["kind"]].check_tasks
    if check_tasks is not None:
        check_tasks(spec, env, tasks, where)


def _check_weights(spec: dict, where: str) -> None:
    """weights given or learned; the learned weights' step size a share."""
    if "weights" in spec:
        one_of(f"agent.weights {where}", spec["weights"], ("given", "learned"))
    if spec.get("weights") == "learned":  # read by the learned weights only
        try:
            share(f"agent.weight_rate {where}", spec.get("weight_rate", 0.5))
        except ValueError as err:
            raise ConfigError(f"{err} (the learned weights' step size)") from None


def check_plan(spec: dict, events: list[Event], dims: int | None = None) -> None:
    """Replay the events on the composition's resolutions: ValueError naming the first
    event that cannot apply (removing a resolution not there, priorities or red_weights
    of the wrong length, the last Shepherd removed, an attention box of other than `dims`
    axes, the game's (None: not checked), or for a resolution that is no member)."""
    have = list(spec.get("resolutions") or [])
    if spec.get("kind") == "shepherd":
        have = have[:1]
    for event in events:
        c, where = event.change, f"agent.events (step {event.step}, {event.what})"
        if isinstance(c, Add):
            have.append(c.resolution)
        elif isinstance(c, Remove):
            if c.resolution not in have:
                raise ValueError(
                    f"{where}: no Shepherd of resolution {c.resolution} (members: {have})"
                )
            if len(have) == 1:
                raise ValueError(f"{where}: cannot remove the last Shepherd")
            have.remove(c.resolution)
        elif isinstance(c, Attention):
            _check_attention_plan(where, c, have, dims)
        key, values = _per_member(c)
        if values is not None and len(values) != len(have):
            raise ValueError(
                f"{where}: {key} gives {len(values)} numbers for {len(have)} Shepherds {have}"
            )


def _per_member(c) -> tuple[str, tuple | None]:
    """The change's numbers given one per member Shepherd, and their key; None if none."""
    if isinstance(c, Priorities):
        return "priorities", c.values
    if isinstance(c, Weights):
        return "red_weights", c.reds
    return "", None


def _check_attention_plan(where: str, c: Attention, have: list[int], dims: int | None) -> None:
    axes = len(c.low)
    if dims is not None and axes != dims:
        raise ValueError(
            f"{where}: attention.box's corners give {axes} number(s); the game has "
            f"{dims} axes, one number each"
        )
    if c.resolution is not None and c.resolution not in have:
        raise ValueError(
            f"{where}: attention.resolution {c.resolution} is no member at its step "
            f"(members: {have})"
        )
