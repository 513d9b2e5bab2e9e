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
from omegaconf import DictConfig, OmegaConf, open_dict
from shepherd.cli import help as app_help
from shepherd.cli.hydra_patches import (
    hydra_error_line,
    mode_from_the_command_line,
    refuse_config_errors_in_one_line,
)
from shepherd.conf import CONF_DIR, experiment_choice, experiment_choices

import hydra_plugins
from shepherd.harness.checks import check
from shepherd.harness.schema import ConfigError, register
from shepherd.harness.store import StoreError
from shepherd.harness.sweep import run_sweep, sweep_lock

register()
app_help.install()  # conf/hydra/help/shepherd.yaml's $SHEPHERD_GROUPS, on demand


def _checkout_plugins() -> None:
    """Let Hydra find the repository's own sweeper (hydra_plugins/shepherd_optuna) in an
    editable install: setuptools' editable finder gives the hydra_plugins namespace a path
    entry that Hydra's plugin scan cannot list. A wheel installs the plugin beside Hydra's
    own, where this adds nothing."""
    beside = Path(__file__).resolve().parent.parent / "hydra_plugins"
    if (beside / "shepherd_optuna").is_dir() and str(beside) not in list(hydra_plugins.__path__):
        hydra_plugins.__path__.append(str(beside))


_checkout_plugins()


def summary(out: Path) -> str:
    """The table printed after a sweep (shepherd/report/console.py)."""
    from shepherd.report.console import console_summary

    return console_summary(out)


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
            outcome = run_sweep(data, out, trial=_trial_watch(data))
            if outcome.pruned:  # no run of the trial is stored, nor run after it
                raise JobPruned(outcome.pruned)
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


class JobPruned(Exception):
    """A search's trial its pruner stopped (the message says at which step)."""


def _trial_watch(data: dict) -> dict | None:
    """The spec a search with a pruner (hydra.sweeper.pruner, hydra_plugins/shepherd_optuna)
    sends its trial's first seed, which reports to the study (harness/trial_watch.py)."""
    sweeper = HydraConfig.get().sweeper if _searching() else {}
    if not sweeper.get("pruner"):
        return None
    from functools import partial

    from shepherd.report.objective import run_value

    return {
        "storage": sweeper.storage,
        "study": sweeper.study_name,
        "trial": int(HydraConfig.get().job.num),  # the sweeper numbers jobs as trials
        "pruner": OmegaConf.to_container(sweeper.pruner, resolve=True),
        "every": int(sweeper.report_every),
        "seed": data["first_seed"],
        "value": partial(run_value, objective=data["objective"]),
    }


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
    except JobPruned as pruned:  # not a failure: the search tells Optuna so
        from optuna.exceptions import TrialPruned

        print(f"shepherd-run: job {job} {pruned}", file=sys.stderr)
        raise TrialPruned(str(pruned)) from None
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


def moved_experiment(argv: list[str]) -> str | None:
    """The one-line error for `experiment=<name>` of an experiment that conf/experiment/
    files under a folder (or renamed) since: Hydra's own lists every option. A user's
    --config-dir may hold an experiment of that name: then it is theirs."""
    dirs = [Path(b) for a, b in zip(argv, argv[1:]) if a in ("--config-dir", "-cd")]
    dirs += [Path(a.split("=", 1)[1]) for a in argv if a.startswith("--config-dir=")]
    for arg in argv:
        if arg.startswith("experiment="):
            name = arg.split("=", 1)[1]
            theirs = any((d / "experiment" / f"{name}.yaml").is_file() for d in dirs)
            shipped = name in experiment_choices()
            choice = None if shipped or theirs else experiment_choice(name)
            if choice:
                return (
                    f"experiment={name} is now experiment={choice} (its results still go "
                    f"to outputs/{name})"
                )
            searched = dirs or any(a.startswith("hydra.searchpath") for a in argv)
            if not (shipped or theirs or searched):  # Hydra's list omits the folders
                folders = sorted({c.split("/")[0] + "/" for c in experiment_choices() if "/" in c})
                return (
                    f"experiment={name}: no such experiment; allowed: quick, single or one "
                    f"under {', '.join(folders)} (shepherd-run --help lists them)"
                )
    return None


def experiment_sweepers(name: str) -> list[str]:
    """The sweepers conf/experiment/<name>.yaml picks in its defaults list (a search/tune_*:
    `- override /hydra/sweeper: optuna`); [] for a missing file."""
    path = CONF_DIR / "experiment" / f"{name}.yaml"
    text = path.read_text() if path.is_file() else ""
    return re.findall(r"override /hydra/sweeper: *(\w+)", text)


def missing_sweeper(argv: list[str]) -> str | None:
    """The one-line error for a search whose sweeper plugin is not installed (Hydra's own
    says only that the config group option is not found), else None."""
    chosen = [a.split("=", 1)[1] for a in argv if a.lstrip("+~").startswith("hydra/sweeper=")]
    for arg in argv:  # an experiment that picks its sweeper (conf/experiment/search/)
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


#: the multirun flags; any other flag (--config-name, ...) leaves the objective to each job
MULTIRUN_FLAGS = ("-m", "--multirun")


def multirun_objective_error(argv: list[str]) -> str | None:
    """The one-line error of an objective that every job of a multirun would fail on (a
    search's trials all failing end in Optuna's "No trials are completed yet"), checked
    on the config without the swept values before the sweeper starts, and of a
    hydra.sweeper.pruner Hydra cannot make; None if there is none, or it depends on a
    swept key, or this is no multirun."""
    from hydra import compose, initialize_config_dir
    from hydra.core.override_parser.overrides_parser import OverridesParser

    from shepherd.harness.compose import NAME_KEYS, compositions
    from shepherd.report.objective import ObjectiveError, check_objective

    flags = [a for a in argv if a.startswith("-")]
    if not flags or any(f not in MULTIRUN_FLAGS for f in flags):
        return None
    try:
        overrides = OverridesParser.create().parse_overrides([a for a in argv if a not in flags])
        fixed = [o.input_line for o in overrides if not o.is_sweep_override()]
        with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
            cfg = compose(config_name="config", overrides=fixed, return_hydra_config=True)
        sweeper = cfg.hydra.sweeper
        swept = {o.key_or_group for o in overrides if o.is_sweep_override()}
        swept |= set(sweeper.get("params") or {})
        with open_dict(cfg):
            del cfg["hydra"]  # its own interpolations need a running Hydra
        data = OmegaConf.to_container(cfg, resolve=True)
        names = [spec["name"] for spec in compositions(data)]
    except Exception:  # Hydra or the jobs' own checks say what is wrong
        return None
    pruner = sweeper.get("pruner")
    if pruner:  # Hydra makes it with the sweeper, and says only "IS THE PLUGIN INSTALLED?"
        try:
            from hydra.utils import instantiate

            instantiate(pruner)
        except Exception as err:
            return f"hydra.sweeper.pruner cannot be made: {hydra_error_line(err)}"
    if any(key.split(".")[0] == "objective" for key in swept):
        return None
    renames = {"agent", "experiment", "presets"} | {f"agent.{k}" for k in NAME_KEYS}
    if any(
        key in renames or key.startswith(("experiment.", "presets.", "agent@")) for key in swept
    ):
        names = None  # the compositions' names may differ by job
    searching = not str(sweeper.get("_target_", "")).endswith("BasicSweeper")
    try:
        check_objective(data["objective"], names, required=searching)
    except ObjectiveError as err:
        return f"{err} (checked before the first {'trial' if searching else 'job'})"
    return None


def main() -> None:
    argv = sys.argv[1:]
    error = moved_experiment(argv) or missing_sweeper(argv) or multirun_objective_error(argv)
    if error:
        print(f"shepherd-run: error: {error}", file=sys.stderr)
        sys.exit(2)
    refuse_config_errors_in_one_line()
    mode_from_the_command_line(argv)
    app()
    if FAILED_JOBS:  # a multirun: every job ran; say which failed and exit non-zero
        jobs = ", ".join(job for job, _ in FAILED_JOBS)
        print(f"shepherd-run: {len(FAILED_JOBS)} job(s) failed: {jobs}", file=sys.stderr)
        sys.exit(1)


if __name__ == "__main__":
    main()
