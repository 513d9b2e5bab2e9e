"""Deep baselines' speed on a goal task: ms per env step of SAC+HER (conf/agent/sac_her.yaml)
and DQN+HER (conf/agent/dqn_maze.yaml) on PointMaze UMaze, one torch thread as run_one sets.

Run: python bench/deep_goal_speed.py [--steps 3000] [--env pointmaze|pointmass]. Each preset
trains as a run does (shepherd.agents.deep_goal.run_goal's env and model); the figure is the
wall time of the `--steps` steps after learning_starts (a train step per env step) over
their number, and the process's CPU time over them (less sensitive to other programs on a
shared machine). Also printed: the steps before learning_starts (env, policy and buffer only),
the model's construction (a 10^6-transition buffer) and the bare env's step.
"""

from __future__ import annotations

import argparse
import time
from dataclasses import asdict

import numpy as np
from omegaconf import OmegaConf
from shepherd.conf import CONF_DIR

from shepherd.harness.envs import goal_task
from shepherd.harness.kinds import spec_of
from shepherd.harness.schema import AgentConfig, GoalEnvConfig

PRESETS = ("sac_her", "dqn_maze")


def preset_spec(name: str) -> dict:
    """conf/agent/<name>.yaml over AgentConfig's defaults, as the kind's spec."""
    values = OmegaConf.to_container(OmegaConf.load(CONF_DIR / "agent" / f"{name}.yaml"))
    return {**spec_of({**asdict(AgentConfig()), **values}), "name": name}


def time_run(spec: dict, env: dict, steps: int) -> dict:
    """Seconds of model construction, and ms per step before and after learning_starts
    (wall; and CPU while training)."""
    import torch
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.vec_env import DummyVecEnv

    from shepherd.agents.deep import build_model, learning_starts
    from shepherd.agents.deep_goal import make_goal_recorder
    from shepherd.harness.kinds.deep import deep_settings

    torch.set_num_threads(1)
    settings = deep_settings(spec)
    starts = learning_starts(settings)
    total = starts + steps
    outer, recorder = make_goal_recorder(settings, goal_task(env), seed=0, steps=total)
    begin = time.perf_counter()
    model = build_model(settings, DummyVecEnv([lambda: outer]), 0, policy="MultiInputPolicy")
    built = time.perf_counter()
    marks = {}

    class Clock(BaseCallback):
        def _on_step(self) -> bool:
            if recorder.t in (1, starts + 1, total):
                marks[recorder.t] = time.perf_counter(), time.process_time()
            return recorder.t < total

    model.learn(total_timesteps=total, callback=Clock())
    return {
        "build_s": built - begin,
        "warmup_ms": 1e3 * (marks[starts + 1][0] - marks[1][0]) / starts,
        "train_ms": 1e3 * (marks[total][0] - marks[starts + 1][0]) / (steps - 1),
        "train_cpu_ms": 1e3 * (marks[total][1] - marks[starts + 1][1]) / (steps - 1),
    }


def env_step_ms(env: dict, steps: int = 2000) -> float:
    """ms per step of the bare env (random forces, restarts included)."""
    from shepherd.env.goal.pointmaze import make_goal_env

    single = make_goal_env(goal_task(env))
    single.reset(seed=0)
    rng = np.random.default_rng(0)
    pushes = rng.uniform(-1, 1, size=(steps, 2)).astype(np.float32)
    begin = time.perf_counter()
    for push in pushes:
        _, _, terminated, truncated, _ = single.step(push)
        if terminated or truncated:
            single.reset()
    return 1e3 * (time.perf_counter() - begin) / steps


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=3000, help="timed steps after learning_starts")
    parser.add_argument("--env", default="pointmaze", choices=("pointmaze", "pointmass"))
    args = parser.parse_args()
    env = {**asdict(GoalEnvConfig()), "name": args.env}  # UMaze, episodic, 300-step episodes
    print(f"{args.env} UMaze, one torch thread; bare env step: {env_step_ms(env):.3f} ms")
    for name in PRESETS:
        t = time_run(preset_spec(name), env, args.steps)
        print(
            f"{name:9s} {t['train_ms']:6.2f} ms/step training ({t['train_cpu_ms']:.2f} ms CPU; "
            f"{args.steps} steps after learning_starts), {t['warmup_ms']:.2f} ms/step before, "
            f"model built in {t['build_s']:.2f} s"
        )


if __name__ == "__main__":
    main()
