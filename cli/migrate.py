"""`shepherd-migrate <results folder>`: rename the runs' old run.json and events.parquet to
_run.json and _events.parquet, so runs/ reads as one dataset (docs/store.md, "Reading the results
elsewhere"), and re-hash the folder's random, greedy and monolithic runs, whose specs now
record only the keys those kinds read, so `shepherd-run` on the same config skips them as
done (docs/store.md, "Older folders")."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from shepherd.harness.store import StoreError


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="shepherd-migrate", description=__doc__)
    parser.add_argument("folder", help="a shepherd-run results folder (holds runs/)")
    args = parser.parse_args(argv)
    from shepherd.harness.migrate import migrate

    try:
        done = migrate(Path(args.folder))
    except StoreError as err:
        print(f"shepherd-migrate: error: {err}", file=sys.stderr)
        return 2
    print(
        f"{len(done.renamed)} run folder(s) renamed to the dataset layout, "
        f"{len(done.migrated)} run(s) re-hashed, {len(done.current)} already current "
        f"in {args.folder}"
    )
    for where, why in done.strays:  # left as they are: the user's files
        print(f"shepherd-migrate: warning: {where}: {why}", file=sys.stderr)
    for where, why in done.damaged:  # left as they are: a sweep redoes a damaged run
        print(f"shepherd-migrate: warning: {where}: {why}", file=sys.stderr)
    for where, why in done.refused:
        print(f"shepherd-migrate: error: refused {where}: {why}", file=sys.stderr)
    if done.refused:
        print(
            f"shepherd-migrate: {len(done.refused)} run(s) left as they are; shepherd-run "
            "overwrite=true recomputes them",
            file=sys.stderr,
        )
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
