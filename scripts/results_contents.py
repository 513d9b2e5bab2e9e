"""results/CONTENTS.md: what the reference folders hold (compositions, seeds, steps, size on
disk, the compute per 1,000 steps, the machines that measured it; for a search's study,
its trials and best value) and the command that extends each.

Run: python scripts/results_contents.py [results] (writes results/CONTENTS.md).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from shepherd.conf import experiment_choice

from shepherd.harness.store import read_experiment, scan_folder, seed_list


def size_of(folder: Path) -> int:
    """Bytes of what the repository keeps: not the report (results/.gitignore)."""
    kept = (p for p in folder.rglob("*") if "report" not in p.relative_to(folder).parts[:1])
    return sum(p.stat().st_size for p in kept if p.is_file())


def planned_seeds(name: str, config: dict) -> int | str:
    """The seeds the experiment's own file asks for, or the last sweep's if it asked more:
    the command that completes the folder."""
    import yaml
    from shepherd.conf import CONF_DIR

    choice = experiment_choice(name) or name
    path = CONF_DIR / "experiment" / f"{choice}.yaml"
    own = yaml.safe_load(path.read_text()).get("seeds") if path.is_file() else None
    asked = [n for n in (own, config.get("seeds")) if isinstance(n, int)]
    return max(asked) if asked else "N"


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
    seeds = planned_seeds(name, config)
    lines += [
        "",
        "Extend it to the experiment's seeds (the finished runs are skipped):",
        "",
        "```bash",
        f"shepherd-run experiment={experiment_choice(name) or name} seeds={seeds} "
        f"out=results/{folder.name} workers=1 batch_size=1",
        "```",
        "",
    ]
    return lines


def describe_study(folder: Path) -> list[str]:
    """A search's study (results/<name>/study.db): its trials by state, the best trial, and
    the command that resumes it. Needs optuna (the tune extra)."""
    import optuna
    from optuna.trial import TrialState

    study = optuna.load_study(study_name=folder.name, storage=f"sqlite:///{folder}/study.db")
    trials = study.get_trials(deepcopy=False)
    stopped = sum(bool(t.user_attrs.get("stopped")) for t in trials)  # redone as new trials
    states = {
        s: sum(t.state == s and not t.user_attrs.get("stopped") for t in trials) for s in TrialState
    }
    counts = ", ".join(f"{n} {s.name.lower()}" for s, n in states.items() if n)
    if stopped:
        counts += f"{', ' if counts else ''}{stopped} stopped by a sitting's end (redone)"
    lines = [f"## {folder.name}", "", f"Optuna study `{folder.name}`: {counts or 'no trials'}."]
    done = [t for t in trials if t.state == TrialState.COMPLETE]
    if done:
        best = max(done, key=lambda t: t.value)
        values = ", ".join(f"{k}={v}" for k, v in sorted(best.params.items()))
        lines += ["", f"Best so far: trial {best.number}, {best.value:.6g}, with {values}."]
    lines += [
        "",
        "Resume it (a trial a stopped search left running is run again):",
        "",
        "```bash",
        f"shepherd-run -m experiment={experiment_choice(folder.name)} workers=1",
        "```",
        "",
    ]
    return lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("root", nargs="?", type=Path, default=Path("results"))
    args = parser.parse_args()
    folders = sorted(p for p in args.root.iterdir() if (p / "runs").is_dir())
    studies = sorted(p for p in args.root.iterdir() if (p / "study.db").is_file())
    total = sum(size_of(f) for f in folders + studies)
    lines = [
        "# What results/ holds",
        "",
        f"Written by scripts/results_contents.py. {len(folders)} results folder(s) and "
        f"{len(studies)} search {'study' if len(studies) == 1 else 'studies'}, "
        f"{total / 1e6:.1f} MB in all.",
        "",
    ]
    for folder in folders:
        lines += describe(folder)
    for folder in studies:
        lines += describe_study(folder)
    (args.root / "CONTENTS.md").write_text("\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
