"""`shepherd-run`: run an experiment (Hydra app; any key can be overridden or swept with -m)."""

from __future__ import annotations

import os
import re
import signal
import sys
import traceback
from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf
from shepherd.conf import CONF_DIR

from shepherd.harness.checks import check
from shepherd.harness.schema import ConfigError, register
from shepherd.harness.store import StoreError, read_results
from shepherd.harness.sweep import run_sweep, sweep_lock

register()


def summary(out: Path) -> str:
    """Total reward per run, mean and spread over seeds, per composition."""
    frame = read_results(out, ["reward", "green", "red"])
    totals = frame.groupby(["agent", "seed"], observed=True)[["reward", "green", "red"]].sum()
    totals = totals.astype(float)
    table = totals.groupby("agent", observed=True).agg(
        seeds=("reward", "size"),
        reward=("reward", "mean"),
        sd=("reward", "std"),
        green=("green", "mean"),
        red=("red", "mean"),
    )
    from shepherd.report import natural_key

    table = table.loc[sorted(table.index, key=natural_key)]
    left = [f"left out {path}: {why}" for path, why in frame.attrs.get("left_out", [])]
    return "\n".join([table.round(1).to_string()] + left)


def _out(cfg: dict) -> Path:
    if cfg["out"]:
        return Path(cfg["out"])
    hydra_cfg = HydraConfig.get()
    if hydra_cfg.mode.name == "MULTIRUN":  # one experiment per job, each in its own folder
        return Path(hydra_cfg.runtime.output_dir)
    return Path("outputs") / cfg["experiment"]["name"]


class JobError(Exception):
    """A run that ends with an error the user can act on: `code` is the exit status (2 a
    bad config, folder or file; 1 runs that failed), the message one line."""

    def __init__(self, message: str, code: int):
        super().__init__(message)
        self.code = code


# multirun jobs that failed, as (job number, message): main() exits 1 after the sweep if any
FAILED_JOBS: list[tuple[str, str]] = []


def run(data: dict) -> float | None:
    """Check, sweep into the results folder, print the summary and report; return the
    objective (shepherd/report/objective.py) for a sweeper, None when runs failed."""
    from shepherd.harness.compose import compositions
    from shepherd.report.objective import (
        ObjectiveError,
        check_objective,
        objective_composition,
        objective_value,
    )

    try:
        check(data)
        names = [spec["name"] for spec in compositions(data)]
        check_objective(data["objective"], names, required=_searching())
        out = _out(data)
        with sweep_lock(data, out):  # the summary and report read what this sweep wrote
            outcome = run_sweep(data, out)
            if outcome.interrupted:  # a second Ctrl-C on the way out exits at once
                signal.signal(signal.SIGINT, _exit_at_once)
                signal.signal(signal.SIGTERM, _exit_at_once)
            done = len(outcome.finished)
            print(
                f"{done} run(s) finished, {len(outcome.skipped)} already done, "
                f"{len(outcome.failed)} failed in {outcome.wall:.1f} s -> {out}"
            )
            if (done or outcome.skipped) and not outcome.interrupted:
                print(summary(out))
                if data["report"]:
                    from shepherd.harness.tracking import log_report
                    from shepherd.report import write_report

                    report = write_report(out)
                    print(f"report written to {report}")
                    log_report(data, out, Path(report))  # tracking=mlflow: as artifacts
            value, objective = None, data["objective"]
            reads = objective_composition(objective, names)
            if _multirun() and reads and not outcome.failed and not outcome.interrupted:
                seeds = list(range(data["first_seed"], data["first_seed"] + data["seeds"]))
                value, count = objective_value(out, objective, names, seeds)
                print(
                    f"objective: {objective['metric']} of {reads} = {value:.6g} "
                    f"(mean over {count} seed(s))"
                )
    except (ConfigError, StoreError, ObjectiveError) as err:
        raise JobError(str(err), 2) from None
    except OSError as err:  # the folder's own files (experiment.json) on a full disk
        raise JobError(str(err), 2) from None
    except KeyboardInterrupt:  # outside the sweep's own handling (planning, the report)
        print("interrupted", file=sys.stderr)
        sys.exit(130)
    if outcome.interrupted:
        print(
            "interrupted: finished runs are kept; rerun the same command to resume", file=sys.stderr
        )
        _exit_at_once()  # no interpreter teardown for a second Ctrl-C to land in
    if outcome.failed:
        first = next(iter(outcome.failed.items()))
        raise JobError(f"{len(outcome.failed)} run(s) failed, e.g. {first[0]}: {first[1]}", 1)
    return value


def _multirun() -> bool:
    return HydraConfig.initialized() and HydraConfig.get().mode.name == "MULTIRUN"


def _searching() -> bool:
    """Whether a sweeper that reads the jobs' values runs this job (Optuna, Nevergrad,
    Ax: anything but Hydra's basic grid sweeper)."""
    if not _multirun():
        return False
    target = str(HydraConfig.get().sweeper.get("_target_", ""))
    return not target.endswith("BasicSweeper")


@hydra.main(version_base="1.3", config_path=str(CONF_DIR), config_name="config")
def app(cfg: DictConfig) -> float | None:
    data = OmegaConf.to_container(cfg, resolve=True)
    if not _multirun():
        try:
            return run(data)
        except JobError as err:
            print(f"shepherd-run: error: {err}", file=sys.stderr)
            sys.exit(err.code)
    # a multirun job: a failure is one line on the console and the whole story in the job's
    # folder (error.log). A search (Optuna, ...) gets an exception, which it records as a
    # failed trial; Hydra's grid sweeper, which stops at a failed job, gets None, so the
    # other jobs go on (main() exits 1 at the end)
    job = HydraConfig.get().job.num
    try:
        return run(data)
    except Exception as err:
        log = Path(HydraConfig.get().runtime.output_dir) / "error.log"
        text = "".join(traceback.format_exception(err))
        try:
            log.parent.mkdir(parents=True, exist_ok=True)
            log.write_text(f"{' '.join(HydraConfig.get().overrides.task)}\n\n{text}")
            where = f" (traceback in {log})"
        except OSError:
            where = ""
        message = str(err) if isinstance(err, JobError) else f"{type(err).__name__}: {err}"
        print(f"shepherd-run: job {job} failed: {message}{where}", file=sys.stderr)
        FAILED_JOBS.append((str(job), message))
        if _searching():
            raise TrialFailed(message) from None
        return None


class TrialFailed(Exception):
    """A search's trial that failed (the one-line message; error.log has the rest)."""


def _exit_at_once(signum=None, frame=None) -> None:
    """Exit 130 now: the runs are written, the lock goes with the process."""
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(130)


#: Hydra sweeper plugins the shipped searches use: the override that picks each, its module
#: and the extra that installs it (shepherd_optuna: Optuna's, resumable; hydra_plugins/)
SWEEPERS = {
    "optuna": ("hydra_plugins.hydra_optuna_sweeper", "tune"),
    "shepherd_optuna": ("hydra_plugins.hydra_optuna_sweeper", "tune"),
}


def installed(module: str) -> bool:
    """Whether a dotted module can be imported (find_spec raises, not returns None, when
    its parent package, e.g. the hydra_plugins namespace, is absent)."""
    import importlib.util

    try:
        return importlib.util.find_spec(module) is not None
    except ModuleNotFoundError:
        return False


def experiment_sweepers(name: str) -> list[str]:
    """The sweepers conf/experiment/<name>.yaml picks in its defaults list (a tune_*
    search: `- override /hydra/sweeper: optuna`); [] for a missing file."""
    path = CONF_DIR / "experiment" / f"{name}.yaml"
    text = path.read_text() if path.is_file() else ""
    return re.findall(r"override /hydra/sweeper: *(\w+)", text)


def missing_sweeper(argv: list[str]) -> str | None:
    """The one-line error for a search whose sweeper plugin is not installed (Hydra's own
    says only that the config group option is not found), else None."""
    chosen = [a.split("=", 1)[1] for a in argv if a.lstrip("+~").startswith("hydra/sweeper=")]
    for arg in argv:  # an experiment that picks its sweeper (conf/experiment/tune_*.yaml)
        if arg.startswith("experiment="):
            chosen += experiment_sweepers(arg.split("=", 1)[1])
    for name in chosen:
        module, extra = SWEEPERS.get(name, (None, None))
        if module and not installed(module):
            return (
                f"hydra/sweeper={name} needs its Hydra plugin: "
                f"python -m pip install 'shepherd-rl[{extra}]'"
            )
    return None


def main() -> None:
    missing = missing_sweeper(sys.argv[1:])
    if missing:
        print(f"shepherd-run: error: {missing}", file=sys.stderr)
        sys.exit(2)
    app()
    if FAILED_JOBS:  # a multirun: every job ran; say which failed and exit non-zero
        jobs = ", ".join(job for job, _ in FAILED_JOBS)
        print(f"shepherd-run: {len(FAILED_JOBS)} job(s) failed: {jobs}", file=sys.stderr)
        sys.exit(1)


if __name__ == "__main__":
    main()
