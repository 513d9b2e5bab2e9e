"""One report over several results folders (`shepherd-report A B --out DIR`, or a Hydra
multirun's folder of jobs 0/, 1/, ...): the inputs resolved and checked, the compositions
labelled by the overrides that differ between the folders."""

from __future__ import annotations

import re
from pathlib import Path

from shepherd.harness.store import StoreError
from shepherd.report.load import load
from shepherd.report.provenance import Part, labels_of
from shepherd.report.write import _swap_in, _write_files


def is_results_folder(folder: Path) -> bool:
    return (Path(folder) / "runs").is_dir()


def jobs_of(folder: Path) -> tuple[list[Path], list[tuple[str, str]]]:
    """A multirun folder's job folders (<n>/ holding runs/, in job order) and the jobs
    left out (no runs/: a job that failed before it wrote), as (path, why)."""
    jobs = sorted(
        (p for p in Path(folder).iterdir() if p.is_dir() and re.fullmatch(r"\d+", p.name)),
        key=lambda p: int(p.name),
    )
    kept = [j for j in jobs if is_results_folder(j)]
    return kept, [(str(j), "a multirun job without runs/") for j in jobs if j not in kept]


def resolve(paths: list[Path], out: Path | None) -> tuple[list[Path], Path, list]:
    """The results folders a report over `paths` reads, where it goes, and the multirun jobs
    left out. StoreError (one line, naming the path) for a path that is neither a results
    folder nor a multirun folder, a folder given twice, several folders without --out, or
    an --out that would overwrite results (inside a folder's runs/, a results folder or
    one holding them, or a folder that is not a report)."""
    folders, skipped = [], []
    for path in map(Path, paths):
        if not path.is_dir():
            raise StoreError(f"{path}: no such folder")
        if is_results_folder(path):
            folders.append(path)
            continue
        jobs, left = jobs_of(path)
        if not jobs:
            raise StoreError(
                f"{path}: not a shepherd results folder (no runs/) nor a multirun folder "
                "(no <n>/runs/ job folders)"
            )
        folders += jobs
        skipped += left
    real = [f.resolve() for f in folders]
    if len(set(real)) < len(real):
        twice = next(f for f, r in zip(folders, real) if real.count(r) > 1)
        raise StoreError(f"{twice}: given twice")
    if out is None:
        if len(paths) > 1:
            raise StoreError("several results folders need --out DIR, the report's folder")
        out = Path(paths[0]) / "report"
    check_out(Path(out), real)
    return folders, Path(out), skipped


def check_out(out: Path, folders: list[Path]) -> None:
    """StoreError unless writing the report into `out` (swapped in whole) leaves every
    results folder as it is."""
    where = out.resolve()
    for folder in folders:
        if where.is_relative_to(folder / "runs"):
            raise StoreError(f"--out {out} is inside {folder}/runs; give a folder outside runs/")
        if folder.is_relative_to(where):
            raise StoreError(f"--out {out} holds the results folder {folder}; give another")
    if where.exists() and (not where.is_dir() or is_results_folder(where)):
        raise StoreError(f"--out {out} is not a report folder; give a new or a report's folder")
    if where.is_dir() and any(where.iterdir()) and not (where / "report.md").exists():
        raise StoreError(
            f"--out {out} holds files and no report.md (not a report folder: it would be "
            "replaced whole); give a new or a report's folder"
        )


def write_comparison(
    folders: list[Path],
    to: Path,
    window: int = 1000,
    points: int = 500,
    resamples: int = 2000,
    seed: int = 0,
    left_out: list[tuple[str, str]] = (),
) -> Path:
    """Write one report into `to` comparing the compositions of several results folders
    (e.g. a Hydra multirun's jobs), each composition labelled `<label> / <name>` by the
    overrides that differ between the folders (provenance.labels_of). Each folder's table
    rows and comparisons are its own report's numbers (its own seeded resampling); steps to
    reach and recovery after events stay in each folder's own report.

    Raises StoreError if a folder cannot be read, or the folders' games or run lengths
    differ (their curves and scores would not compare).
    """
    folders = [Path(f) for f in folders]
    parts = [
        Part(f, label, load(f, window, points)) for f, label in zip(folders, labels_of(folders))
    ]
    _comparable(parts)
    for part in parts:
        for run in part.loaded.runs:
            run.source, run.agent = part.label, f"{part.label} / {run.agent}"
    parts[0].loaded.left_out = list(left_out) + parts[0].loaded.left_out
    return _swap_in(
        Path(to), lambda build: _write_files(parts, build, window, resamples, seed, None)
    )


def _comparable(parts: list[Part]) -> None:
    """StoreError naming the folders unless they play one game (one env name, WaterWorld or
    a goal task) with one run length."""
    for what, key in (
        ("game", lambda r: (r.config.get("env") or {}).get("name")),
        ("run length", lambda r: r.steps),
    ):
        seen = {}
        for part in parts:
            for value in {key(r) for r in part.loaded.runs}:
                seen.setdefault(value, part.folder)
        if len(seen) > 1:
            raise StoreError(
                f"the folders differ in their {what}: "
                + ", ".join(f"{v} ({f})" for v, f in seen.items())
                + "; a report compares folders of one game and run length"
            )
