"""Run one batch: E seeds of one agent on E continuous games (WaterWorld boards, or a goal
task's envs), in lockstep; no I/O."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from shepherd.agents.base import Agent
from shepherd.agents.compute import ComputeMeter
from shepherd.env.goal.vector import GoalVectorEnv
from shepherd.env.waterworld.envs import WaterWorldVectorEnv


@dataclass
class Trace:
    """Per-step records of a batch, each (T, E): reward float32, green and red int8 catches
    (a goal task: goals reached, and 0), reset bool (the board was re-dealt, or the episode
    restarted, on that step); a goal task's success bool (info["success"]), else None."""

    reward: np.ndarray
    green: np.ndarray
    red: np.ndarray
    reset: np.ndarray
    success: np.ndarray | None = None
    #: per run, the compute its learner spent (`shepherd.agents.compute.ComputeMeter.record`)
    compute: list[dict] | None = None


def run_batch(
    agent: Agent, env: WaterWorldVectorEnv, seeds, steps: int, progress=None, watch=None
) -> Trace:
    """Play `steps` steps of continuous play, the agent acting and learning on every step.

    Args:
        agent: any `Agent` with `agent.num_runs == env.num_envs`.
        env: a continuous `WaterWorldVectorEnv` (or anything with its reset/step,
            `events` and `continuous`, like `PLEVectorEnv`), or a goal task's
            `GoalVectorEnv`; run b's game is seeded with seeds[b].
        seeds: E ints, the game seeds.
        steps: T.
        progress: optional callable(steps_done) called now and then.
        watch: optional callable(trace, steps_done) called every `watch.every` steps
            with the trace so far (live tracking, `shepherd.harness.tracking.LiveBatch`).

    The step's catches and re-deals are read through `env.events(info)`
    (`shepherd.env.view.StepEvents`). A
    transition on which the board was re-dealt (an episode restarted) is not learned
    from: the player's jump back to the centre is not a consequence of its action.
    """
    if not getattr(env, "continuous", False):
        raise ValueError("run_batch needs a continuous env (the board is re-dealt by itself)")
    e = env.num_envs
    trace = Trace(
        np.zeros((steps, e), np.float32),
        np.zeros((steps, e), np.int8),
        np.zeros((steps, e), np.int8),
        np.zeros((steps, e), bool),
    )
    # WaterWorld's agents read its flat observations as they are (their fast path); a goal
    # task's dict observations are read through its WorldView
    goal_task = isinstance(getattr(env, "inner", env), GoalVectorEnv)  # ScheduledVectorEnv's
    see = env.view if goal_task else _as_is
    if goal_task:
        trace.success = np.zeros((steps, e), bool)
    obs, _ = env.reset(seed=list(seeds))
    seen = see(obs)
    meter = ComputeMeter(steps)  # the env's step and view on one side, act and learn on the other
    meter.start()
    for t in range(steps):
        actions = agent.act(seen)
        meter.env_started()
        next_obs, reward, _, _, info = env.step(actions)
        events = env.events(info)
        seen_next = see(next_obs)
        meter.env_stopped()
        agent.learn(seen, actions, reward, seen_next, ~events.reset)
        agent.observe(reward, events.good, events.bad, events.reset)
        trace.reward[t], trace.green[t], trace.red[t], trace.reset[t] = (
            reward,
            events.good,
            events.bad,
            events.reset,
        )
        if trace.success is not None:
            trace.success[t] = info["success"]
        obs, seen = next_obs, seen_next
        if progress is not None and (t + 1) % 1000 == 0:
            progress(t + 1)
        if watch is not None and (t + 1) % watch.every == 0:
            watch(trace, t + 1)
    trace.compute = [meter.record(runs=e)] * e
    return trace


def _as_is(obs):
    return obs


def run_deep(spec: dict, env: dict, seeds, steps: int, progress=None, watch=None) -> Trace:
    """Train E dqn/ppo/sac runs one after the other (sb3 owns its loop); the (T, E) Trace
    that `run_batch` gives the lockstep agents, with a goal task's success column.

    Args:
        spec: a composition of kind dqn, ppo or sac.
        env: the env config (name waterworld, or a goal task's: pointmaze, pointmass).
        seeds: E game seeds; each run's learner seed is `learner_seed(seed)`.
        steps: T.
        progress: optional callable(steps_done_now), called every 1,000 steps of a run.
        watch: optional LiveBatch; `watch.run(i)` watches the i-th seed's run as it trains.
    """
    from shepherd.agents.deep import run_one
    from shepherd.agents.deep_goal import run_goal
    from shepherd.env.goal.vector import GOAL_ENVS
    from shepherd.harness.envs import goal_task, rules_of
    from shepherd.harness.events import task_events
    from shepherd.harness.kinds.deep import deep_settings
    from shepherd.lifelong.task import ScheduledEnv

    goal = env["name"] in GOAL_ENVS
    run, game = (run_goal, goal_task(env)) if goal else (run_one, rules_of(env))
    events = task_events(env)
    wrap = (lambda game: ScheduledEnv(game, events)) if events else None
    settings = deep_settings(spec)
    runs = [
        run(settings, game, s, steps, progress, wrap, None if watch is None else watch.run(i))
        for i, s in enumerate(seeds)
    ]
    trace = Trace(
        *(
            np.stack([getattr(r, k) for r in runs], axis=1)
            for k in ("reward", "green", "red", "redealt")
        )
    )
    if hasattr(runs[0], "success"):  # a goal task's GoalRecorder
        trace.success = np.stack([r.success for r in runs], axis=1)
    trace.compute = [r.compute.record() for r in runs]
    return trace
