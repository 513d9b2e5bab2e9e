"""The objects a checked composition runs: its agent and its batched game."""

from __future__ import annotations

import numpy as np

from shepherd.agents.base import agent_seed_sequence
from shepherd.agents.deep import DEEP_KINDS
from shepherd.harness.envs import game_args, goal_task, rules_of
from shepherd.harness.kinds import AGENT_KINDS
from shepherd.harness.schema import GOAL_ENV_NAMES, ConfigError


def make_agent(spec: dict, rules, seeds: list[int]):
    """The agent of one composition for runs `seeds`, each run with its own generator (its
    decisions held for `spec["hold"]` steps when that is over 1)."""
    kind = spec["kind"]
    if kind in DEEP_KINDS:
        raise ConfigError(
            f"agent.kind {kind} trains through shepherd.harness.runner.run_deep, not as a "
            "lockstep Agent"
        )
    agent = core = _make_agent(spec, rules, seeds)
    if spec.get("replay", 0):
        from shepherd.agents.replay import ReplayedAgent, replay_seed_sequence

        streams = [np.random.default_rng(replay_seed_sequence(s)) for s in seeds]
        agent = ReplayedAgent(agent, spec["replay"], streams)
    from shepherd.lifelong.events import agent_events

    events = agent_events(spec)
    from shepherd.lifelong.weights import GoalKindWeights, relabels

    weights = None
    if relabels(spec, events):
        learned = spec.get("weights", "given") == "learned"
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

            args = _shepherd_args(spec)
            if red_weight is not None:
                args["red_weight"] = red_weight
            # a member's own draws are unused: the Multi-Shepherd draws for all
            return Shepherd(resolution, rules, len(seeds), 0, **args)

        agent = ScheduledAgent(agent, core, events, make_shepherd, weights)
    return agent


def _make_agent(spec: dict, rules, seeds: list[int]):
    from shepherd.agents.baselines import (
        GreedyVelocityAgent,
        MonolithicQ,
        PathFollowAgent,
        RandomAgent,
    )

    kind = spec["kind"]
    e = len(seeds)
    rngs = [np.random.default_rng(agent_seed_sequence(s)) for s in seeds]
    try:
        if kind in ("shepherd", "multi"):
            return _shepherds(spec, rules, e, rngs)
        if kind == "random":
            return RandomAgent(e, rngs, rules.num_actions)
        if kind == "greedy":
            return GreedyVelocityAgent(rules, e, spec["gain"])
        if kind == "scripted":
            return PathFollowAgent(rules, e, spec["gain"])
        if kind == "monolithic":
            return MonolithicQ(
                rules,
                e,
                spec["resolutions"][0],
                spec["offset_resolution"],
                rng=rngs,
                **_learner(spec),
            )
    except ValueError as err:
        raise ConfigError(f"composition {spec['name']}: {err}") from None
    raise ConfigError(f"agent.kind must be one of {', '.join(AGENT_KINDS)}; got {kind!r}")


def _learner(spec: dict) -> dict:
    """The tabular Q-learners' arguments."""
    return {k: spec[k] for k in ("alpha", "gamma", "epsilon", "q_init")}


def _shepherd_args(spec: dict) -> dict:
    """A Shepherd's arguments from a composition's spec."""
    return dict(
        _learner(spec),
        target=spec["target"],
        green_weight=spec["green_weight"],
        red_weight=spec["red_weight"],
        red_scale=spec.get("red_scale", "fixed"),
        velocity_bins=spec["velocity_bins"],
        velocity_scale=spec["velocity_scale"],
        velocity_edges=spec.get("velocity_edges"),
        shared=spec["shared"],
        n_step=spec.get("n_step", 1),
        n_step_max=spec.get("n_step_max", False),
    )


def _shepherds(spec: dict, rules, e: int, rngs: list):
    """A Shepherd, or a Multi-Shepherd of one per resolution."""
    from shepherd.agents.multi import MultiShepherd
    from shepherd.agents.shepherd import Shepherd

    shepherd = _shepherd_args(spec)
    tilings = spec.get("tilings", 1)
    offsets = spec.get("tiling_offsets", "diagonal")
    if spec["kind"] == "shepherd":
        if tilings != 1:
            from shepherd.agents.tiles import TiledShepherd

            return TiledShepherd(
                spec["resolutions"][0], rules, e, rngs, tilings, offsets=offsets, **shepherd
            )
        return Shepherd(spec["resolutions"][0], rules, e, rngs, **shepherd)
    shepherd.pop("epsilon")
    return MultiShepherd.of(
        spec["resolutions"],
        rules,
        e,
        rngs,
        spec["priorities"],
        spec["mode"],
        spec["tolerance"],
        spec["epsilon"],
        red_weights=spec.get("red_weights"),
        tilings=tilings,
        tiling_offsets=offsets,
        **shepherd,
    )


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
    from shepherd.lifelong.events import task_events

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
