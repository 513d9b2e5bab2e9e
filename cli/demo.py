"""`shepherd-demo`: play the reference policies on the batched WaterWorld and print a table."""

from __future__ import annotations

import argparse
import sys
import time

from shepherd.env import Boards, Rules
from shepherd.env.waterworld.policies import play


def _positive(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value <= 0:
        raise argparse.ArgumentTypeError(f"must be a positive integer, got {text!r}")
    return value


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="shepherd-demo",
        description="Random and greedy-velocity on E WaterWorld boards at once (continuous play).",
    )
    parser.add_argument("--steps", type=_positive, default=20_000, help="steps per board")
    parser.add_argument("--seeds", type=_positive, default=4, help="boards (seeds 0..K-1)")
    parser.add_argument("--creeps", type=_positive, default=8, help="creeps per board")
    args = parser.parse_args(argv)
    rules = Rules(num_creeps=args.creeps)
    print(
        f"WaterWorld {rules.width}x{rules.height}, {rules.num_creeps} creeps, "
        f"{args.seeds} seeds x {args.steps:,} steps, continuous play"
    )
    print(
        f"{'policy':16s} {'reward/seed':>12s} {'green':>8s} {'red':>8s} {'boards won':>11s} "
        f"{'board-steps/s':>14s}"
    )
    for policy in ("random", "greedy_velocity"):
        boards = Boards(rules, args.seeds, continuous=True)
        boards.deal(seeds=range(args.seeds))
        start = time.perf_counter()
        totals = play(
            boards, policy, args.steps, action_seeds=[10_000 + s for s in range(args.seeds)]
        )
        rate = args.seeds * args.steps / (time.perf_counter() - start)
        print(
            f"{policy:16s} {totals.reward.mean():12.1f} {totals.green.mean():8.1f} "
            f"{totals.red.mean():8.1f} {totals.game_overs.mean():11.1f} {rate:14,.0f}"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
