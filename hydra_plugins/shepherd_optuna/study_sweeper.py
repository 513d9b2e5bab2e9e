"""`hydra/sweeper=shepherd_optuna`: Hydra's Optuna sweeper (hydra-optuna-sweeper 1.3) with
a study that outlives the command, so a stopped search resumes with the same command.

The plain plugin passes `storage` and `study_name` to `optuna.create_study(...,
load_if_exists=True)` and nothing more: the SQLite file's folder must exist before any job
makes it, `n_trials` more trials run on every call, job numbers start at 0 again (a resumed
trial would land in an old trial's folder), and a trial stopped by Ctrl-C stays RUNNING in
the study for ever. Here, with a storage:

- the sweep folder is made and locked for the search (a second search of it is refused);
- `n_trials` counts the study's trials: a rerun runs only those still missing;
- job folders are the trials' numbers, so `<sweep dir>/<n>` is trial n of the study;
- a trial left RUNNING by a stopped search is told FAIL (user attribute `stopped`, not
  counted in n_trials) and queued again with its values; its job folder becomes the new
  trial's, so the runs it finished are skipped (the store resumes), not run again;
- with `pruner` (an Optuna pruner's Hydra config, e.g. `_target_:
  optuna.pruners.MedianPruner`), each trial's first seed reports the objective of its
  steps so far every `report_every` steps (shepherd/harness/trial_watch.py), and a trial
  the pruner stops is told PRUNED (its value: the last one reported), not FAIL.

Optuna's own log lines go through Hydra's logging (no colour codes in a redirected log).
No `from __future__ import annotations`: Hydra loads this module outside sys.modules, where
a dataclass cannot resolve string annotations.
"""

import functools
import logging
import sys
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

try:  # the tune extra; without it this plugin is absent (shepherd-run names the extra)
    from hydra.core.config_store import ConfigStore
    from hydra_plugins.hydra_optuna_sweeper.config import OptunaSweeperConf
    from hydra_plugins.hydra_optuna_sweeper.optuna_sweeper import OptunaSweeper
except ImportError:
    OptunaSweeper = None

log = logging.getLogger(__name__)
STOPPED = "stopped"  # the user attribute of a trial a stopped search left RUNNING


def sqlite_folder(storage) -> Path | None:
    """The folder of a `sqlite:///<path>` storage's file, None for another storage."""
    text = str(storage)
    if not text.startswith("sqlite:///"):
        return None
    path = text[len("sqlite:///") :]
    return Path(path).parent if path and path != ":memory:" else None


def stamp_new_storage(url: str) -> None:
    """Create a new RDB storage's tables and stamp its schema version, committed.

    Optuna 2.10 (the newest the sweeper plugin takes) stamps a new database's alembic
    version on a connection it never commits: SQLAlchemy 2 rolls it back, and the next
    check fails (a bare AssertionError in get_current_version). A database that has the
    version, or optuna's tables from before alembic, is left alone.
    """
    import os

    import alembic.migration
    import alembic.script
    import optuna
    import sqlalchemy
    from optuna.storages import _rdb
    from optuna.storages._rdb import models

    if int(optuna.__version__.split(".")[0]) >= 3 or int(sqlalchemy.__version__[0]) < 2:
        return
    engine = sqlalchemy.create_engine(url)
    try:
        with engine.begin() as connection:  # committed when the block ends
            context = alembic.migration.MigrationContext.configure(connection)
            if context.get_current_revision() is not None:
                return
            if sqlalchemy.inspect(connection).has_table("studies"):
                return  # optuna's own, from before alembic: optuna stamps its base version
            models.BaseModel.metadata.create_all(connection)
            script = alembic.script.ScriptDirectory(
                os.path.join(os.path.dirname(_rdb.__file__), "alembic")
            )
            context.stamp(script, script.get_current_head())
    finally:
        engine.dispose()


def plain_optuna_logging() -> None:
    """Optuna's records to Hydra's handlers: its default handler colours every line
    (colorlog), even into a file."""
    import optuna

    optuna.logging.disable_default_handler()
    optuna.logging.enable_propagation()


def resume(study, n_trials: int) -> tuple[int, int, dict[int, int]]:
    """Tell the trials a stopped search left RUNNING failed and queue their values again.

    Returns (the number the next asked trial gets: the first queued one's, else the next
    new one's; the trials still to run for n_trials in all; each stopped trial's number ->
    the number of the queued trial that redoes it).
    """
    from optuna.exceptions import ExperimentalWarning
    from optuna.trial import Trial, TrialState

    trials = study.get_trials(deepcopy=False)
    stale = [t for t in trials if t.state == TrialState.RUNNING]
    for trial in stale:
        Trial(study, trial._trial_id).set_user_attr(STOPPED, True)
        study.tell(trial.number, state=TrialState.FAIL)
        log.info(f"Trial {trial.number} was stopped: told failed, its values queued again")
    waiting = [t.number for t in trials if t.state == TrialState.WAITING]
    with warnings.catch_warnings():  # "enqueue_trial is experimental" since Optuna 1.2
        warnings.simplefilter("ignore", ExperimentalWarning)
        for trial in stale:
            study.enqueue_trial(trial.params)
    queued = [
        t.number
        for t in study.get_trials(deepcopy=False)
        if t.state == TrialState.WAITING and t.number >= len(trials)
    ]
    redone = dict(zip((t.number for t in stale), sorted(queued)))
    gone = {t.number for t in stale}
    spent = [
        t
        for t in trials
        if t.state != TrialState.WAITING and t.number not in gone and not t.user_attrs.get(STOPPED)
    ]
    return min(waiting, default=len(trials)), max(0, n_trials - len(spent)), redone


def hand_over(sweep_dir: Path, redone: dict[int, int]) -> None:
    """Move each stopped trial's job folder to the trial that redoes it (`resume`), so that
    its finished runs (same values, same run hashes) are skipped, not run again. A folder
    already there is left alone."""
    for old, new in redone.items():
        source, target = Path(sweep_dir) / str(old), Path(sweep_dir) / str(new)
        if source.is_dir() and not target.exists():
            source.rename(target)
            log.info(f"Trial {new} continues in trial {old}'s folder: {target}")


def reseed(sampler, seed, number: int) -> None:
    """Seed a resumed search's sampler from (its seed, the next trial's number): seeded as
    new, TPE's random start-up trials would draw the first trials' values again."""
    import numpy as np

    if number == 0:
        return
    if seed is None or not hasattr(sampler, "_rng"):  # Optuna 2.10's Random and TPE samplers
        sampler.reseed_rng()
        return
    state = int(np.random.SeedSequence([int(seed), number]).generate_state(1)[0])
    sampler._rng = np.random.RandomState(state)
    inner = getattr(sampler, "_random_sampler", None)  # TPE's start-up sampler
    if inner is not None and hasattr(inner, "_rng"):
        inner._rng = np.random.RandomState(state + 1)


def check_pruner(impl, pruner, report_every) -> None:
    """Refuse a pruner the search cannot use, before any trial: SystemExit(2), one line.
    (Hydra makes `pruner` from its config with the sweeper; shepherd-run's main() says
    first when it cannot.)"""
    import optuna

    why = None
    if not isinstance(pruner, optuna.pruners.BasePruner):
        why = f"is not an Optuna pruner: {pruner!r}"
    elif impl.storage is None:
        why = "needs hydra.sweeper.storage: each trial's runs report to the study there"
    elif isinstance(impl.sampler, functools.partial):
        why = "does not take the grid sampler, which tries every point anyway"
    elif int(report_every) < 1:
        why = f"needs hydra.sweeper.report_every >= 1 steps, got {report_every}"
    if why:
        print(f"shepherd-run: error: hydra.sweeper.pruner {why}", file=sys.stderr)
        sys.exit(2)


def told(ret, directions: int):
    """(state, values, error) to tell Optuna of a job's return: COMPLETE with its value, PRUNED
    for a job that raised TrialPruned, FAIL (with the error) for anything else."""
    from hydra.core.utils import JobStatus
    from optuna.exceptions import TrialPruned
    from optuna.trial import TrialState

    # the job's exception, read where JobReturn keeps it: reading return_value would print
    # "Error executing job" for a pruned trial too
    if ret.status == JobStatus.FAILED and isinstance(ret._return_value, TrialPruned):
        return TrialState.PRUNED, None, None
    try:
        value = ret.return_value
        values = [float(value)] if directions == 1 else [float(v) for v in value]
        if len(values) != directions:
            raise ValueError(f"{len(values)} value(s) for {directions} direction(s)")
        return TrialState.COMPLETE, values, None
    except Exception as err:
        return TrialState.FAIL, None, err


def take_reports(impl, trial) -> None:
    """Copy into this process's view of `trial` the values its job's runs reported to the
    study: Optuna 2.10 caches a trial in the process that asked for it and does not read
    it back, so a PRUNED trial would get no value and the sampler would see no reports."""
    import optuna

    stored = optuna.load_study(study_name=impl.study_name, storage=impl.storage)
    reported = stored.trials[trial.number].intermediate_values
    for step, value in sorted(reported.items()):
        trial.report(value, step)


def pruning_sweep(impl, arguments) -> None:
    """The plain sweeper's ask, launch, tell loop (OptunaSweeperImpl.sweep), telling a
    pruned trial PRUNED; the best trial in <sweep dir>/optimization_results.yaml."""
    import optuna
    from hydra_plugins.hydra_optuna_sweeper._impl import create_params_from_overrides
    from omegaconf import OmegaConf

    impl._process_searchspace_config()
    space, fixed = create_params_from_overrides(
        impl._parse_sweeper_params_config() + list(arguments)
    )
    space = {**(impl.search_space_distributions or {}), **space}
    for name in fixed:
        space.pop(name, None)
    directions = impl._get_directions()
    study = optuna.create_study(
        study_name=impl.study_name,
        storage=impl.storage,
        sampler=impl.sampler,
        directions=directions,
        load_if_exists=True,
    )
    to_go = impl.n_trials
    while to_go > 0:
        trials = [study.ask() for _ in range(min(to_go, impl.n_jobs))]
        overrides = impl._configure_trials(trials, space, fixed)
        returns = impl.launcher.launch(overrides, initial_job_idx=impl.job_idx)
        impl.job_idx += len(returns)
        failures = []
        for trial, ret in zip(trials, returns):
            state, values, error = told(ret, len(directions))
            if state == optuna.trial.TrialState.PRUNED:
                take_reports(impl, trial)
            study.tell(trial, state=state, values=values)
            if error is not None:
                log.warning(f"Trial {trial.number} failed: {error}")
                failures.append(error)
            elif state == optuna.trial.TrialState.PRUNED:
                log.info(f"Trial {trial.number} pruned")
        if failures and len(failures) / len(returns) > impl.max_failure_rate:
            raise failures[0]
        to_go -= len(trials)
    done = [t for t in study.trials if t.state == optuna.trial.TrialState.COMPLETE]
    if done and len(directions) == 1:
        best = study.best_trial
        log.info(f"Best trial {best.number}: value {best.value}, parameters {best.params}")
        results = {"name": "optuna", "best_params": best.params, "best_value": best.value}
        OmegaConf.save(
            OmegaConf.create(results), f"{impl.config.hydra.sweep.dir}/optimization_results.yaml"
        )


if OptunaSweeper is not None:

    class StudySweeper(OptunaSweeper):
        """OptunaSweeper whose study, given a storage, resumes, and whose trials a pruner
        may stop (the module's docstring)."""

        def __init__(self, *args, pruner=None, report_every=10000, **kwargs):
            super().__init__(*args, **kwargs)
            self.pruner, self.report_every = pruner, report_every

        def sweep(self, arguments):
            from shepherd.harness.lock import folder_lock
            from shepherd.harness.store import StoreError

            plain_optuna_logging()
            impl = self.sweeper
            pruner = self.pruner
            if pruner:
                check_pruner(impl, pruner, self.report_every)
            if impl.storage is None:
                return impl.sweep(arguments)
            folder = Path(impl.sweep_dir)
            try:
                with folder_lock(folder, "shepherd-run -m (a search)"):
                    where = sqlite_folder(impl.storage)
                    if where is not None:
                        where.mkdir(parents=True, exist_ok=True)
                    if "://" in str(impl.storage):
                        stamp_new_storage(str(impl.storage))
                    self._resume()
                    return pruning_sweep(impl, arguments) if pruner else impl.sweep(arguments)
            except StoreError as err:  # another search holds the folder, or it is not writable
                print(f"shepherd-run: error: {err}", file=sys.stderr)
                sys.exit(2)

        def _resume(self) -> None:
            import optuna

            impl = self.sweeper
            try:
                study = optuna.load_study(study_name=impl.study_name, storage=impl.storage)
            except KeyError:  # a new study
                return
            impl.job_idx, to_run, redone = resume(study, impl.n_trials)
            hand_over(Path(impl.sweep_dir), redone)
            if not isinstance(impl.sampler, functools.partial):  # a GridSampler's is
                reseed(impl.sampler, impl.config.hydra.sweeper.sampler.get("seed"), impl.job_idx)
            log.info(
                f"Study {impl.study_name}: {impl.job_idx} trial(s) stored, "
                f"{to_run} of n_trials={impl.n_trials} to run"
            )
            impl.n_trials = to_run

    @dataclass
    class StudySweeperConf(OptunaSweeperConf):
        _target_: str = "hydra_plugins.shepherd_optuna.study_sweeper.StudySweeper"
        pruner: Any = None  # an Optuna pruner's Hydra config (module docstring)
        report_every: int = 10000  # env steps between a pruned search's reports

    ConfigStore.instance().store(
        group="hydra/sweeper", name="shepherd_optuna", node=StudySweeperConf, provider="shepherd"
    )
