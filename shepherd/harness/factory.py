"""The objects a checked composition runs: its agent and its batched game."""

from __future__ import annotations

import numpy as np

from shepherd.agents.base import agent_seed_sequence
from shepherd.harness.envs import game_args, goal_task, rules_of
from shepherd.harness.kinds import kind_of
from shepherd.harness.kinds.tabular import shepherd_args
from shepherd.harness.schema import GOAL_ENV_NAMES, ConfigError

_shepherd_args = shepherd_args  # the name tests/lifelong build Shepherds by


def make_agent(spec: dict, rules, seeds: list[int]):
    """The agent of one composition for runs `seeds`, each run with its own generator (its
    decisions held for `spec["hold"]` steps when that is over 1)."""
    kind = spec["kind"]
    if kind_of(kind).build is None:
        raise ConfigError(
            f"agent.kind {kind} trains through shepherd.harness.runner.run_deep, not as a "
            "lockstep Agent"
        )
    agent = core = _make_agent(spec, rules, seeds)
    if spec.get("replay", 0):
        from shepherd.agents.replay import ReplayedAgent, replay_seed_sequence

        streams = [np.random.default_rng(replay_seed_sequence(s)) for s in seeds]
        agent = ReplayedAgent(agent, spec["replay"], streams)
    from shepherd.harness.events import agent_events

    events = agent_events(spec)
    from shepherd.lifelong.weights import GoalKindWeights, relabels

    weights = None
    learned = spec.get("weights", "given") == "learned"
    if relabels(learned, events):
        agent = weights = GoalKindWeights(agent, rules.dims, learned, spec.get("weight_rate", 0.5))
    hold = spec.get("hold", 1)
    if spec.get("hold_until", "steps") == "cell":
        from shepherd.agents.decisions import CellDecisions

        agent = CellDecisions(agent, hold, spec.get("hold_unit") or hold)
    elif hold != 1:
        from shepherd.agents.hold import HeldActions

        agent = HeldActions(agent, hold)
    if events:
        from shepherd.lifelong.agent import ScheduledAgent

        def make_shepherd(resolution: int, red_weight):
            from shepherd.agents.shepherd import Shepherd

            args = shepherd_args(spec)
            if red_weight is not None:
                args["red_weight"] = red_weight
            # a member's own draws are unused: the Multi-Shepherd draws for all
            return Shepherd(resolution, rules, len(seeds), 0, **args)

        agent = ScheduledAgent(agent, core, events, make_shepherd, weights)
    return agent


def _make_agent(spec: dict, rules, seeds: list[int]):
    """The kind's agent for runs `seeds` (its builder in the registry), each with its own
    generator."""
    build = kind_of(spec["kind"]).build
    rngs = [np.random.default_rng(agent_seed_sequence(s)) for s in seeds]
    try:
        return build(spec, rules, len(seeds), rngs)
    except ValueError as err:
        raise ConfigError(f"composition {spec['name']}: {err}") from None


def world_of(env: dict):
    """What the agents of an env config know of its world: WaterWorld's `Rules`, or a goal
    task's `PointArena` (`shepherd.env.goal.vector`)."""
    if env["name"] in GOAL_ENV_NAMES:
        from shepherd.env.goal.pointmaze import arena_of

        return arena_of(goal_task(env))[0]
    return rules_of(env)


def composition_env(spec: dict, env: dict) -> dict:
    """The env config a composition's runs play: the experiment's, with the brake action
    where the composition asks for it (agent.brake; `shepherd.env.goal.vector.forces`)."""
    return {**env, "brake": True} if spec.get("brake") else env


def make_env(env: dict, num_runs: int):
    """The continuous batched game for one batch (or E real PLE games for name "ple", or E
    goal envs in lockstep for a goal task), its task changing at `env.events`' steps."""
    from shepherd.harness.events import task_events

    game = _make_env(env, num_runs)
    events = task_events(env)
    if not events:
        return game
    from shepherd.lifelong.task import ScheduledVectorEnv

    return ScheduledVectorEnv(game, events)


def _make_env(env: dict, num_runs: int):
    if env["name"] in GOAL_ENV_NAMES:
        from shepherd.env.goal.pointmaze import make_goal_vector_env

        try:
            return make_goal_vector_env(goal_task(env), num_runs)
        except ImportError as err:
            raise ConfigError(str(err)) from None
    from shepherd.env.waterworld.envs import WaterWorldVectorEnv

    args = game_args(env)
    try:
        rules_of(env)
    except ValueError as err:
        raise ConfigError(f"env: {err}") from None
    if env["name"] == "ple":
        from shepherd.env.waterworld.ple_adapter import PLEVectorEnv

        if args.pop("dims", 2) != 2:
            raise ConfigError("env.dims: the real PLE plays two axes only (use env=waterworld)")
        args.pop("depth", None)
        return PLEVectorEnv(num_runs, **args, continuous=True)
    return WaterWorldVectorEnv(num_runs, **args, continuous=True)
