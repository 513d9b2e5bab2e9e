"""The checks of a composition's events (shepherd/lifelong/events.py): its agent events
and goal-kind weights, and the task events it must play (its kind's `Kind.check_tasks`)."""

from __future__ import annotations

from shepherd.checks import share
from shepherd.harness.check_common import one_of
from shepherd.harness.check_env import check_creeps
from shepherd.harness.kinds import KINDS
from shepherd.harness.schema import GOAL_ENV_NAMES, ConfigError


def check_events(spec: dict, cfg: dict) -> None:
    """A composition's agent events and `weights`, and the task events it must play;
    ConfigError naming the bad event or key."""
    from shepherd.harness.factory import world_of
    from shepherd.lifelong.agent import check_plan
    from shepherd.lifelong.events import agent_events, task_events
    from shepherd.lifelong.weights import relabels

    env, where = cfg["env"], f"(composition {spec['name']})"
    try:
        tasks = task_events(env, cfg["steps"])
        events = agent_events(spec, cfg["steps"])
        check_plan(spec, events, world_of(env).dims)
    except ValueError as err:  # EventError among them
        raise ConfigError(f"{err} {where}") from None
    _check_weights(spec, where)
    if relabels(spec, events) and env["name"] in GOAL_ENV_NAMES:
        raise ConfigError(
            f"agent.weights learned and agent swap events {where} read WaterWorld's two "
            f"creep kinds; a goal task (env.name={env['name']}) has one"
        )
    for event in (e for e in tasks if e.what == "num_creeps"):
        check_creeps(f"env.events (step {event.step}) num_creeps", event.spec["num_creeps"])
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
