"""An agent's cost per step against MuJoCo's, on PointMaze (needs the maze extra).

Run: python bench/maze_speed.py [--steps 5000] [--maze UMaze]. For one run (E = 1, a
control loop) and for E = 8 in lockstep, it times separately, over the same loop:
PointMaze's step (through GoalVectorEnv: the env's step and the action mapping), building
the agents' WorldView, and the agent's act + learn, for maze_shepherd (N10), maze_multi
(N5 + N10), their numpy-kernel twins and the scripted controller, and any `--preset` as a
run builds it (e.g. `--preset maze_multi_fine --brake`). Prints microseconds per run-step
(median of three passes) and the agent's share of an env step.
"""

from __future__ import annotations

import argparse
import time
from dataclasses import asdict

import numpy as np

from shepherd.agents.baselines import PathFollowAgent
from shepherd.agents.hold import HeldActions
from shepherd.agents.multi import MultiShepherd
from shepherd.agents.shepherd import Shepherd
from shepherd.env.goal.pointmaze import arena_of, make_goal_vector_env
from shepherd.harness.envs import goal_task
from shepherd.harness.schema import GoalEnvConfig

SETTINGS = dict(alpha=0.3, gamma=0.98, q_init=0.5, red_weight=0.0, velocity_bins=3)


def agents(arena, e: int, kernels: str) -> dict:
    multi = MultiShepherd.of(
        [5, 10], arena, e, 0, [0.5, 1.0], "lexicographic", 0.01, kernels=kernels, **SETTINGS
    )
    return {
        f"N10 hold 10 ({kernels})": HeldActions(
            Shepherd(10, arena, e, 0, kernels=kernels, **SETTINGS), 10
        ),
        f"N10 every step ({kernels})": Shepherd(10, arena, e, 0, kernels=kernels, **SETTINGS),
        f"Multi(5, 10) hold 10 ({kernels})": HeldActions(multi, 10),
    }


def time_loop(agent, cfg: dict, e: int, steps: int) -> tuple[float, float, float]:
    """(env, view, agent) microseconds per run-step over `steps` steps."""
    env = make_goal_vector_env(goal_task(cfg), e)
    obs, _ = env.reset(seed=list(range(e)))
    seen = env.view(obs)
    t_env = t_view = t_agent = 0
    for _ in range(steps):
        t0 = time.perf_counter_ns()
        actions = agent.act(seen)
        t1 = time.perf_counter_ns()
        next_obs, reward, _, _, info = env.step(actions)
        t2 = time.perf_counter_ns()
        seen_next = env.view(next_obs)
        t3 = time.perf_counter_ns()
        agent.learn(seen, actions, reward, seen_next, ~info["redealt"])
        t4 = time.perf_counter_ns()
        t_agent += (t1 - t0) + (t4 - t3)
        t_env += t2 - t1
        t_view += t3 - t2
        seen = seen_next
    scale = 1e3 * steps * e
    return t_env / scale, t_view / scale, t_agent / scale


def preset_agent(name: str, arena, e: int, overrides: dict):
    """conf/agent/<name>.yaml (with `overrides`) built as a run builds it (the factory: its
    hold, decisions on cell changes, replay), for seeds 0..e-1."""
    from omegaconf import OmegaConf
    from shepherd.conf import CONF_DIR

    from shepherd.harness.factory import make_agent
    from shepherd.harness.kinds import spec_of
    from shepherd.harness.schema import AgentConfig

    values = OmegaConf.to_container(OmegaConf.load(CONF_DIR / "agent" / f"{name}.yaml"))
    spec = {**spec_of({**asdict(AgentConfig()), **values, **overrides}), "name": name}
    return make_agent(spec, arena, list(range(e)))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=5000)
    parser.add_argument("--maze", default="UMaze")
    parser.add_argument(
        "--preset",
        action="append",
        default=[],
        metavar="NAME[:KEY=VALUE,...]",
        help="also time conf/agent/NAME.yaml as a run builds it, with overrides, e.g. "
        "maze_multi:hold=20,hold_until=cell,hold_unit=10 (repeatable)",
    )
    parser.add_argument("--brake", action="store_true", help="env.brake: the sixth action")
    args = parser.parse_args()
    cfg = asdict(GoalEnvConfig(maze=args.maze, protocol="lifelong", reset_target=True))
    cfg["brake"] = args.brake
    arena, _ = arena_of(goal_task(cfg))
    print(f"PointMaze {args.maze}, {args.steps} steps, us per run-step (median of 3 passes)")
    print(f"{'agent':34s} {'E':>3s} {'env':>7s} {'view':>6s} {'agent':>7s} {'agent/env':>9s}")
    for e in (1, 8):
        for kernels in ("numba", "numpy"):
            built = agents(arena, e, kernels)
            if kernels == "numba":
                built["scripted"] = PathFollowAgent(arena, e)
                for text in args.preset:
                    name, _, rest = text.partition(":")
                    pairs = [p.split("=", 1) for p in rest.split(",") if p]
                    overrides = {k: yaml_value(v) for k, v in pairs}
                    built[text] = preset_agent(name, arena, e, overrides)
            for name, agent in built.items():
                time_loop(agent, cfg, e, 200)  # compile and warm up
                passes = np.array([time_loop(agent, cfg, e, args.steps) for _ in range(3)])
                env_us, view_us, agent_us = np.median(passes, axis=0)
                print(
                    f"{name:34s} {e:3d} {env_us:7.1f} {view_us:6.1f} {agent_us:7.1f} "
                    f"{agent_us / env_us:9.2f}"
                )


def yaml_value(text: str):
    """An override's value as YAML reads it (20 -> int, cell -> str, [5, 10] -> list)."""
    import yaml

    return yaml.safe_load(text)


if __name__ == "__main__":
    main()
