"""`shepherd-report <results folder>`: figures, a table with confidence intervals, left-outs."""

from __future__ import annotations

import argparse
import sys

from shepherd.store import StoreError


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="shepherd-report", description=__doc__)
    parser.add_argument("folder", help="a shepherd-run results folder (holds runs/)")
    parser.add_argument("--window", type=int, default=1000, help="smoothing window, steps")
    parser.add_argument("--points", type=int, default=500, help="points per curve")
    parser.add_argument("--resamples", type=int, default=2000, help="bootstrap resamples")
    parser.add_argument("--seed", type=int, default=0, help="bootstrap seed")
    args = parser.parse_args(argv)
    for name in ("window", "points", "resamples"):
        if getattr(args, name) < 1:
            parser.error(f"--{name} must be a positive integer, got {getattr(args, name)}")
    from shepherd.report import write_report

    try:
        out = write_report(args.folder, args.window, args.points, args.resamples, args.seed)
    except StoreError as err:
        print(f"shepherd-report: error: {err}", file=sys.stderr)
        return 2
    print(f"report written to {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
