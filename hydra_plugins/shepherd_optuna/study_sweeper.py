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
  trial's, so the runs it finished are skipped (the store resumes), not run again.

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


if OptunaSweeper is not None:

    class StudySweeper(OptunaSweeper):
        """OptunaSweeper whose study, given a storage, resumes (the module's docstring)."""

        def sweep(self, arguments):
            from shepherd.harness.lock import folder_lock
            from shepherd.harness.store import StoreError

            plain_optuna_logging()
            impl = self.sweeper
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
                    return impl.sweep(arguments)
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

    ConfigStore.instance().store(
        group="hydra/sweeper", name="shepherd_optuna", node=StudySweeperConf, provider="shepherd"
    )
