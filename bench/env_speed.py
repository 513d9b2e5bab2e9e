"""WaterWorld throughput: board-steps/s of the single and batched games (8 creeps, random actions;
PLE's two axes unless the line says otherwise).

Run: python bench/env_speed.py [--seconds 2]. Prints one line per configuration and the
ratios to the single game and to the real PLE (41,348 steps/s with 8 creeps on this kind of
2-core machine, docs/waterworld.md).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from shepherd.env import Board, Boards, Rules, WaterWorld, WaterWorldVectorEnv

PLE_STEPS_PER_S = 41348.3  # PLE act() only, 8 creeps, pygame 2.6.1 (ple-reference-stats.json)


def _rate(step, actions: np.ndarray, boards: int, seconds: float) -> float:
    """Board-steps/s of `step(actions[t])`, cycling through the action rows for `seconds`."""
    done, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        for row in actions:
            step(row)
        done += len(actions)
    return done * boards / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--seconds", type=float, default=2.0, help="time per measurement")
    args = parser.parse_args()
    rules = Rules(num_creeps=8)
    rng = np.random.default_rng(0)
    rows = []

    board = Board(rules, continuous=True)
    board.deal(0)
    single_actions = rng.integers(0, 5, size=5000).tolist()
    single = _rate(board.step, single_actions, 1, args.seconds)
    rows.append(("single engine (Board.step)", 1, single))
    env = WaterWorld(num_creeps=8, continuous=True)
    env.reset(seed=0)
    rows.append(
        (
            "single env (WaterWorld.step, obs + info)",
            1,
            _rate(env.step, single_actions, 1, args.seconds),
        )
    )
    for e in (1, 16, 128):
        boards = Boards(rules, e, continuous=True)
        boards.deal(seeds=range(e))
        actions = rng.integers(0, 5, size=(2000, e))
        rows.append(
            (
                f"batched engine (Boards.step), E={e}",
                e,
                _rate(boards.step, actions, e, args.seconds),
            )
        )
    for dims in (1, 3):  # the other numbers of axes (docs/dimensions.md), 2D + 1 actions
        boards = Boards(Rules(num_creeps=8, dims=dims), 128, continuous=True)
        boards.deal(seeds=range(128))
        actions = rng.integers(0, 2 * dims + 1, size=(2000, 128))
        rows.append(
            (
                f"batched engine, dims={dims}, E=128",
                128,
                _rate(boards.step, actions, 128, args.seconds),
            )
        )
    venv = WaterWorldVectorEnv(num_envs=128, num_creeps=8, continuous=True)
    venv.reset(seed=0)
    actions = rng.integers(0, 5, size=(2000, 128))
    rows.append(
        (
            "vector env (WaterWorldVectorEnv.step), E=128",
            128,
            _rate(venv.step, actions, 128, args.seconds),
        )
    )

    print(f"{'configuration':48s} {'board-steps/s':>14s} {'x single':>9s} {'x PLE':>7s}")
    for name, _, rate in rows:
        print(f"{name:48s} {rate:14,.0f} {rate / single:9.2f} {rate / PLE_STEPS_PER_S:7.2f}")


if __name__ == "__main__":
    main()
