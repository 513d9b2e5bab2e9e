"""`shepherd-report <results folder>`: figures, a table with confidence intervals, left-outs,
provenance; for goal tasks (env=pointmaze, pointmass) success rates and goals per 1,000
steps. `shepherd-report A B --out DIR` (or a Hydra multirun's folder) compares the
compositions of several results folders in one report."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from shepherd.checks import positive_number, share
from shepherd.harness.store import StoreError

#: the --reach-* and --recovery-* options, as write_report's `reach` and `recovery` keys
REACH_KEYS = ("reference", "step", "window", "success", "goals")
RECOVERY_KEYS = ("window", "before", "share", "stride")


def parser_of() -> argparse.ArgumentParser:
    """shepherd-report's options."""
    parser = argparse.ArgumentParser(prog="shepherd-report", description=__doc__)
    parser.add_argument(
        "folders",
        nargs="+",
        metavar="folder",
        help="a shepherd-run results folder (holds runs/); several, or a multirun folder "
        "(jobs 0/, 1/, ...), give one report comparing their compositions",
    )
    parser.add_argument(
        "--out",
        metavar="DIR",
        help="the report's folder (default <folder>/report; needed for several folders)",
    )
    parser.add_argument("--window", type=int, default=1000, help="smoothing window, steps")
    parser.add_argument("--points", type=int, default=500, help="points per curve")
    parser.add_argument("--resamples", type=int, default=2000, help="bootstrap resamples")
    parser.add_argument("--seed", type=int, default=0, help="bootstrap seed")
    parser.add_argument(
        "--reach-reference",
        metavar="NAME",
        help="composition whose rate the others must reach (default: the "
        "experiment's experiment.reach.reference; none: no table)",
    )
    parser.add_argument("--reach-step", type=int, help="the reference's step (default 50000)")
    parser.add_argument(
        "--reach-window", type=int, help="steps the reach rates are taken over (default 10000)"
    )
    parser.add_argument(
        "--reach-success",
        type=float,
        metavar="SHARE",
        help="goal tasks: steps to reach this success rate, in (0, 1], over the episodes "
        "ending in the trailing --reach-window steps (default: experiment.reach.success; "
        "none: no table)",
    )
    parser.add_argument(
        "--reach-goals",
        type=float,
        metavar="RATE",
        help="goal tasks: steps to reach this many goals per 1,000 steps, > 0, over the "
        "trailing --reach-window steps (default: experiment.reach.goals; none: no table)",
    )
    parser.add_argument(
        "--recovery-window",
        type=int,
        help="runs with events: steps the rate after an event is taken over (default 2000)",
    )
    parser.add_argument(
        "--recovery-before",
        type=int,
        help="runs with events: steps before an event its pre-event rate is taken over "
        "(default 10000)",
    )
    parser.add_argument(
        "--recovery-share",
        type=float,
        metavar="SHARE",
        help="runs with events: share of the pre-event rate that counts as recovered, in "
        "(0, 1] (default 0.9)",
    )
    parser.add_argument(
        "--recovery-stride",
        type=int,
        help="runs with events: grid of the steps to recover, in steps (default 100)",
    )
    return parser


def main(argv: list[str] | None = None) -> int:
    args = parser_of().parse_args(argv)
    bad = bad_value(args)
    if bad:
        print(f"shepherd-report: error: {bad}", file=sys.stderr)
        return 2
    from shepherd.harness.lock import LOCK_NAME, folder_lock
    from shepherd.report import write_report

    try:
        folder = Path(args.folders[0])
        if len(args.folders) > 1 or not _single(folder):
            return _compare(args)
        if not folder.is_dir():
            raise StoreError(f"{folder}: no such folder")
        if not (folder / "runs").is_dir() and not (folder / LOCK_NAME).exists():
            raise StoreError(f"{folder}: not a shepherd results folder (no runs/)")
        if args.out is not None:
            from shepherd.report.compare import check_out

            check_out(Path(args.out), [folder.resolve()])
        reach = {key: getattr(args, f"reach_{key}") for key in REACH_KEYS}
        recovery = {key: getattr(args, f"recovery_{key}") for key in RECOVERY_KEYS}
        with folder_lock(folder, "shepherd-report"):  # not while a sweep writes it
            out = write_report(
                folder,
                args.window,
                args.points,
                args.resamples,
                args.seed,
                reach,
                recovery,
                None if args.out is None else Path(args.out),
            )
    except StoreError as err:
        print(f"shepherd-report: error: {err}", file=sys.stderr)
        return 2
    print(f"report written to {out}")
    return 0


def bad_value(args) -> str | None:
    """The one-line error of the first option given a value out of its range, else None."""
    positive = ("window", "points", "resamples", "reach_step", "reach_window")
    for name in positive + ("recovery_window", "recovery_before", "recovery_stride"):
        if getattr(args, name) is not None and getattr(args, name) < 1:
            return (
                f"--{name.replace('_', '-')} must be a positive integer, got {getattr(args, name)}"
            )
    if args.seed < 0:  # numpy's generators take seeds >= 0
        return f"--seed must be an integer >= 0 (the bootstrap's seed), got {args.seed}"
    checks = (("reach_success", share), ("reach_goals", positive_number))
    for name, check in checks + (("recovery_share", share),):
        try:
            if getattr(args, name) is not None:
                check(f"--{name.replace('_', '-')}", getattr(args, name))
        except ValueError as err:
            return str(err)
    return None


def _single(folder: Path) -> bool:
    """Whether `folder` is read as one results folder, as shepherd-report always has: not a
    multirun folder (no runs/ of its own, job folders <n>/runs/)."""
    from shepherd.report.compare import jobs_of

    return not folder.is_dir() or (folder / "runs").is_dir() or not jobs_of(folder)[0]


def _compare(args) -> int:
    """A report over several results folders (or a multirun's jobs), each locked while it
    is read."""
    from contextlib import ExitStack

    from shepherd.harness.lock import folder_lock
    from shepherd.report.compare import resolve, write_comparison

    if any(getattr(args, k) is not None for k in _SINGLE_ONLY):
        given = [f"--{k.replace('_', '-')}" for k in _SINGLE_ONLY if getattr(args, k) is not None]
        raise StoreError(
            f"{', '.join(given)}: for one results folder only (a report over several leaves "
            "steps to reach and recovery to each folder's own report)"
        )
    folders, out, skipped = resolve(args.folders, None if args.out is None else Path(args.out))
    with ExitStack() as stack:
        for folder in folders:  # not while a sweep writes one of them
            stack.enter_context(folder_lock(folder, "shepherd-report"))
        out = write_comparison(
            folders, out, args.window, args.points, args.resamples, args.seed, skipped
        )
    print(f"report written to {out}")
    return 0


_SINGLE_ONLY = tuple(
    f"{a}_{b}"
    for a, keys in (
        ("reach", ("reference", "step", "window", "success", "goals")),
        ("recovery", ("window", "before", "share", "stride")),
    )
    for b in keys
)


if __name__ == "__main__":
    sys.exit(main())
