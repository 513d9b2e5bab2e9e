"""How many gradient updates a deep learner can do on one core at its env's control rate.

Run: python bench/deep_realtime.py [--steps 2000] [--margin 0.9]. For each deep preset and
its env (SAC+HER and DQN+HER on PointMaze UMaze at 100 Hz; DQN and PPO on WaterWorld at its
30 fps), two runs as shepherd trains them (one torch thread): one with the preset's updates,
one with the updates switched off (sb3's `train_freq` past the run's end: the policy still
acts, the buffer still fills). Both are timed with the runs' own meter (`ComputeMeter`:
process CPU time, the agent's apart from the env's) over the `--steps` steps after
learning_starts. Their difference is the updates' cost. A control period of 1/rate seconds
on one core holds the env's step, the agent's act and `margin` of what is left for updates
(the rest for the OS and jitter), so the learner sustains

    updates per step = (margin / rate - env - act) / (CPU seconds of one update)

and the real-time preset trains every `ceil(1 / updates per step)` steps when that is under
the preset's own rate (PPO: fewer epochs). Printed per preset: the costs in ms, the share of
the period the preset as it is would take, and the schedule that fits. Process CPU time is
less sensitive than wall time to other programs on the machine, but not immune: run it on
a quiet machine and write the figures into the preset with the machine they came from.
"""

from __future__ import annotations

import argparse
import math
import platform
from dataclasses import asdict

import numpy as np
from deep_goal_speed import preset_spec

from shepherd.harness.envs import goal_task, rules_of
from shepherd.harness.schema import EnvConfig, GoalEnvConfig

#: preset -> (env, control rate in Hz): PointMaze's MuJoCo step is 10 ms of simulated time
#: (frame_skip 5 x 2 ms); WaterWorld's game steps at its fps
SETTINGS = {
    "sac_her": ("pointmaze", 100.0),
    "dqn_maze": ("pointmaze", 100.0),
    "dqn": ("waterworld", 30.0),
    "ppo": ("waterworld", 30.0),
}
NEVER = 10**9  # a train_freq past any run's end: the updates switched off


def timed(spec: dict, env_name: str, steps: int) -> tuple[float, float]:
    """(agent, env) CPU ms per step over the run's last `steps` steps (after learning_starts
    for the off-policy kinds; PPO: whole rollouts, at least two), from the run's own
    ComputeMeter."""
    from shepherd.agents.deep import learning_starts
    from shepherd.harness.kinds.deep import deep_settings

    settings = deep_settings(spec)
    if spec["kind"] == "ppo":  # whole rollouts, each followed by its epochs
        n_steps = (spec["sb3_kwargs"] or {}).get("n_steps", 2048)
        starts, steps = 0, n_steps * max(2, -(-steps // n_steps))
    else:
        starts = learning_starts(settings)
    total = starts + steps
    if env_name == "pointmaze":
        from shepherd.agents.deep_goal import run_goal

        env = {**asdict(GoalEnvConfig()), "name": "pointmaze"}  # UMaze, episodic
        recorder = run_goal(settings, goal_task(env), seed=0, steps=total)
    else:
        from shepherd.agents.deep import run_one

        recorder = run_one(settings, rules_of(asdict(EnvConfig())), seed=0, steps=total)
    meter = recorder.compute
    first = -(-starts // meter.window)  # the first whole window after learning_starts
    agent, env_s = meter.agent[first:], meter.env[first:]
    counted = meter.steps - first * meter.window
    return 1e3 * agent.sum() / counted, 1e3 * env_s.sum() / counted


def updates_per_step(spec: dict) -> float:
    """The preset's own gradient updates per env step."""
    kwargs = spec["sb3_kwargs"] or {}
    if spec["kind"] == "ppo":
        n_steps, batch, epochs = (
            kwargs.get("n_steps", 2048),
            kwargs.get("batch_size", 64),
            kwargs.get("n_epochs", 10),
        )
        return epochs * math.ceil(n_steps / batch) / n_steps
    from shepherd.agents.deep import DQN_DEFAULTS

    defaults = DQN_DEFAULTS if spec["kind"] == "dqn" else {"train_freq": 1, "gradient_steps": 1}
    freq = kwargs.get("train_freq", defaults["train_freq"])
    return kwargs.get("gradient_steps", defaults["gradient_steps"]) / freq


def switched_off(spec: dict) -> dict:
    """The spec with its updates switched off (PPO: no epochs is not allowed, so one
    epoch; its cost is then subtracted as one epoch's share)."""
    kwargs = dict(spec["sb3_kwargs"] or {})
    if spec["kind"] == "ppo":
        kwargs["n_epochs"] = 1
    else:
        kwargs["train_freq"] = NEVER
    return {**spec, "sb3_kwargs": kwargs}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=2000, help="timed steps")
    parser.add_argument("--margin", type=float, default=0.9, help="share of a period for work")
    parser.add_argument("--presets", nargs="*", default=list(SETTINGS), choices=list(SETTINGS))
    args = parser.parse_args()
    print(f"{platform.processor() or platform.machine()}, one torch thread, {args.steps} steps")
    for name in args.presets:
        env_name, rate = SETTINGS[name]
        spec = preset_spec(name)
        full_agent, env_ms = timed(spec, env_name, args.steps)
        off_agent, _ = timed(switched_off(spec), env_name, args.steps)
        own = updates_per_step(spec)
        if spec["kind"] == "ppo":  # the switched-off run kept one of the epochs
            epochs = (spec["sb3_kwargs"] or {}).get("n_epochs", 10)
            update_ms = (full_agent - off_agent) / (own * (1 - 1 / epochs))
            act_ms = off_agent - update_ms * own / epochs
        else:
            update_ms, act_ms = (full_agent - off_agent) / own, off_agent
        period = 1e3 / rate
        spare = args.margin * period - env_ms - act_ms
        sustained = spare / update_ms if update_ms > 0 else np.inf
        used = (env_ms + full_agent) / period
        print(
            f"{name:9s} {env_name} {rate:g} Hz (period {period:.1f} ms): env {env_ms:.2f} ms, "
            f"act {act_ms:.2f} ms, one update {update_ms:.2f} ms; the preset's "
            f"{own:.3g} updates/step take {used:.0%} of the period; one core sustains "
            f"{sustained:.2f} updates/step"
        )
        if sustained >= own:
            print(f"{'':9s} fits as it is")
        elif spec["kind"] == "ppo":
            fit = max(1, int(sustained / own * (spec["sb3_kwargs"] or {}).get("n_epochs", 10)))
            print(f"{'':9s} real time: n_epochs {fit}")
        elif sustained <= 0:
            print(f"{'':9s} no update fits: env and act alone take the period")
        else:
            print(f"{'':9s} real time: train_freq {math.ceil(1 / sustained)}, gradient_steps 1")


if __name__ == "__main__":
    main()
