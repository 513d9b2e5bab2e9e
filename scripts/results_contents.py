"""results/CONTENTS.md: what the reference folders hold (compositions, seeds, steps, size on
disk, the compute per 1,000 steps, the machines that measured it) and the command that
extends each.

Run: python scripts/results_contents.py [results] (writes results/CONTENTS.md).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from shepherd.conf import experiment_choice

from shepherd.harness.store import read_experiment, scan_folder, seed_list


def size_of(folder: Path) -> int:
    return sum(p.stat().st_size for p in folder.rglob("*") if p.is_file())


def describe(folder: Path) -> list[str]:
    record = read_experiment(folder) or {}
    config = record.get("config") or {}
    name = (config.get("experiment") or {}).get("name", folder.name)
    found = scan_folder(folder)
    lines = [f"## {folder.name}", ""]
    lines.append(
        f"Experiment `{name}`, {config.get('steps', '?'):,} steps a run, "
        f"{size_of(folder) / 1e6:.1f} MB on disk."
    )
    lines += [
        "",
        "| composition | seeds | agent core-s / 1,000 steps | measured on |",
        "|---|---|---|---|",
    ]
    for agent in sorted({r.agent for r in found.runs}):
        runs = found.of(agent)
        cost = [
            np.mean(r.meta["compute"]["agent_cpu_seconds"]) for r in runs if "compute" in r.meta
        ]
        cpus = sorted({r.meta["compute"]["machine"]["cpu"] for r in runs if "compute" in r.meta})
        spent = f"{np.mean(cost):.2f}" if cost else "-"
        lines.append(
            f"| {agent} | {seed_list(r.seed for r in runs)} ({len(runs)}) | {spent} | "
            f"{', '.join(cpus) or '-'} |"
        )
    if found.left_out:
        lines += ["", f"Left out: {len(found.left_out)} (unfinished or damaged run folders)."]
    seeds = config.get("seeds", "N")
    lines += [
        "",
        "Extend it (more seeds: raise `seeds`; the finished runs are skipped):",
        "",
        "```bash",
        f"shepherd-run experiment={experiment_choice(name) or name} seeds={seeds} "
        f"out=results/{folder.name} workers=1 batch_size=1",
        "```",
        "",
    ]
    return lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("root", nargs="?", type=Path, default=Path("results"))
    args = parser.parse_args()
    folders = sorted(p for p in args.root.iterdir() if (p / "runs").is_dir())
    total = sum(size_of(f) for f in folders)
    lines = [
        "# What results/ holds",
        "",
        f"Written by scripts/results_contents.py. {len(folders)} folder(s), "
        f"{total / 1e6:.1f} MB in all.",
        "",
    ]
    for folder in folders:
        lines += describe(folder)
    (args.root / "CONTENTS.md").write_text("\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
