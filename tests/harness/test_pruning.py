"""A search's pruner (hydra.sweeper.pruner): the trial's first seed reports the objective of
its steps so far, and a pruned trial stops its sweep and is told PRUNED
(shepherd/harness/trial_watch.py, hydra_plugins/shepherd_optuna)."""

from __future__ import annotations

from functools import partial
from types import SimpleNamespace

import numpy as np
import pyarrow.parquet as pq
import pytest

from shepherd.harness.plan import plan
from shepherd.harness.store import run_dir
from shepherd.harness.sweep import execute_batch, run_sweep
from shepherd.harness.trial_watch import Pruned, TrialWatch, watches
from shepherd.report.objective import run_value
from tests.helpers import quiet, search_study, shepherd_run, small

optuna = pytest.importorskip("optuna")
# Optuna 2.10's storage on SQLAlchemy 2 (the sweeper plugin's pin): said once a test, harmless
pytestmark = pytest.mark.filterwarnings("ignore:The ``declarative_base\\(\\)`` function")

FINAL_RATE = {"metric": "final_rate", "window": 0.5, "target": None, "reach_window": 10000}
NEVER = {"_target_": "optuna.pruners.NopPruner"}
AT_ONCE = {"_target_": "optuna.pruners.ThresholdPruner", "lower": 1e12}  # any value is below


def _trial(tmp_path, pruner: dict, seed: int, every: int = 300) -> dict:
    """The spec a new study's first trial sends its runs (cli/run.py's _trial_watch)."""
    from hydra_plugins.shepherd_optuna.study_sweeper import stamp_new_storage

    storage = f"sqlite:///{tmp_path / 'study.db'}"
    stamp_new_storage(storage)  # Optuna 2.10 on SQLAlchemy 2 (study_sweeper.py)
    study = optuna.create_study(study_name="s", storage=storage, direction="maximize")
    trial = study.ask()
    spec = {
        "storage": storage,
        "study": "s",
        "trial": trial.number,
        "pruner": pruner,
        "every": every,
        "seed": seed,
        "value": partial(run_value, objective=FINAL_RATE),
    }
    return spec


def _reported(folder) -> dict:
    """The intermediate values of the first trial of `_trial`'s study in `folder`."""
    return search_study(folder, "s").get_trials()[0].intermediate_values


def test_a_trials_seed_reports_its_objective_as_if_the_run_ended_there(tmp_path):
    cfg = small("experiment=single", "seeds=2", "batch_size=2", "steps=600")
    (batch,) = plan(cfg, tmp_path).batches
    spec = _trial(tmp_path, NEVER, seed=1, every=150)  # the batch's second column
    result = execute_batch((batch, str(tmp_path), {}, None, spec))
    assert result["ok"], result
    table = pq.read_table(run_dir(tmp_path, batch["spec"]["name"], 1) / "steps.parquet")
    reward = table["reward"].to_numpy().astype(np.float64)
    # final_rate over the last half of the steps played so far, at 150, 300, 450, 600
    expected = {t: run_value(reward[:t], FINAL_RATE) for t in range(150, 601, 150)}
    assert _reported(tmp_path) == pytest.approx(expected)
    assert len(set(expected.values())) > 1  # the values say something about the run


def test_a_pruned_batch_writes_no_run_and_says_at_which_step(tmp_path):
    cfg = small("experiment=single", "seeds=1")
    (batch,) = plan(cfg, tmp_path).batches
    spec = _trial(tmp_path, AT_ONCE, seed=0)
    result = execute_batch((batch, str(tmp_path), {}, None, spec))
    assert not result["ok"] and result["pruned"].startswith("pruned at step 300 (value so far")
    assert list(_reported(tmp_path)) == [300]  # the first report is the last
    assert not (tmp_path / "runs").exists()  # an unfinished run is never stored


def test_a_pruned_trial_stops_its_sweep_and_is_neither_failed_nor_interrupted(tmp_path, capsys):
    cfg = small("experiment=single", "seeds=3", "batch_size=1", "workers=1")
    spec = _trial(tmp_path, AT_ONCE, seed=0)
    outcome = run_sweep(cfg, tmp_path, echo=quiet, trial=spec)
    assert outcome.pruned.startswith("pruned at step 300")
    assert not outcome.interrupted and not outcome.failed and not outcome.finished
    said = capsys.readouterr()
    assert "agent=N7/seed=0: pruned at step 300" in said.out + said.err
    assert "the trial's other runs are not run" in said.out + said.err
    assert not (tmp_path / "runs").exists()  # seeds 1 and 2 never started


def test_watches_call_each_on_its_own_interval_for_both_kinds_of_run():
    calls = []

    class Every:
        def __init__(self, every):
            self.every = every

        def __call__(self, trace, done):
            calls.append((self.every, done))

        def run(self, i):
            def watch(recorder):
                calls.append((self.every, i, recorder.t))

            watch.every = self.every
            return watch

    both = watches(Every(200), None, Every(300))
    assert both.every == 100
    for done in range(100, 601, 100):  # run_batch calls it every both.every steps
        both(None, done)
    assert calls == [(200, 200), (300, 300), (200, 400), (200, 600), (300, 600)]
    calls.clear()
    watch = both.run(1)  # a deep run's
    for t in range(100, 601, 100):
        watch(SimpleNamespace(t=t))
    assert calls == [(200, 1, 200), (300, 1, 300), (200, 1, 400), (200, 1, 600), (300, 1, 600)]
    one = Every(5)
    assert watches(None, one) is one and watches(None, None) is None


def test_a_deep_runs_recorder_reports_only_for_the_trials_seed(tmp_path):
    spec = _trial(tmp_path, AT_ONCE, seed=7, every=2)
    watch = TrialWatch(spec, {"seeds": [5, 7]})
    recorder = SimpleNamespace(t=2, reward=np.array([1.0, 0.0, 1.0, 1.0]))
    watch.run(0)(recorder)  # seed 5's run: nothing to report
    assert _reported(tmp_path) == {}
    with pytest.raises(Pruned, match="pruned at step 2"):
        watch.run(1)(recorder)  # seed 7's: final_rate of its first 2 steps (the last one)
    assert _reported(tmp_path) == {2: 0.0}


@pytest.mark.parametrize(
    "change,why",
    [
        ({"storage": None}, "needs hydra.sweeper.storage"),
        ({"sampler": partial(dict)}, "does not take the grid sampler"),
        ({"every": 0}, "report_every >= 1 steps, got 0"),
        ({"pruner": "median"}, "is not an Optuna pruner: 'median'"),
    ],
)
def test_a_pruner_the_search_cannot_use_is_refused_in_one_line(change, why, capsys):
    sweeper = pytest.importorskip("hydra_plugins.shepherd_optuna.study_sweeper")
    given = {"storage": "sqlite:///x.db", "sampler": object(), "every": 100, **change}
    impl = SimpleNamespace(storage=given["storage"], sampler=given["sampler"])
    pruner = change.get("pruner", optuna.pruners.NopPruner())  # Hydra makes it from config
    with pytest.raises(SystemExit) as stop:
        sweeper.check_pruner(impl, pruner, given["every"])
    assert stop.value.code == 2
    (line,) = capsys.readouterr().err.splitlines()
    assert line.startswith("shepherd-run: error: hydra.sweeper.pruner ") and why in line


def test_a_pruner_hydra_cannot_make_is_refused_before_the_first_trial():
    pytest.importorskip("hydra_plugins.hydra_optuna_sweeper")
    from shepherd.cli.run import multirun_objective_error

    bad = "++hydra.sweeper.pruner={_target_:optuna.pruners.NoSuchPruner}"
    error = multirun_objective_error(["-m", "experiment=search/tune_shepherd", bad])
    assert error.startswith("hydra.sweeper.pruner cannot be made: Error locating target")
    assert "optuna.pruners.NoSuchPruner" in error


@pytest.mark.slow
def test_a_search_tells_optuna_its_pruned_trials_and_runs_none_of_their_other_seeds(tmp_path):
    pytest.importorskip("hydra_plugins.hydra_optuna_sweeper")
    from optuna.trial import TrialState

    sweep = tmp_path / "sweep"
    result = shepherd_run(
        "-m",
        "experiment=search/tune_shepherd",
        "steps=600",
        "seeds=2",
        "workers=1",
        "hydra.sweeper.n_trials=2",
        "hydra.sweeper.report_every=200",
        "++hydra.sweeper.pruner={_target_:optuna.pruners.ThresholdPruner,lower:1e12}",
        f"hydra.sweep.dir={sweep}",
        cwd=tmp_path,
    )
    assert result.returncode == 0, result.stderr
    said = result.stdout + result.stderr
    assert said.count("pruned at step 200") >= 2
    assert "failed" not in said and "Error executing job" not in said
    trials = search_study(sweep).get_trials()
    assert [t.state for t in trials] == [TrialState.PRUNED] * 2
    for trial in trials:  # its value is what it reported; no run of it was stored
        assert list(trial.intermediate_values) == [200]
        assert trial.value == trial.intermediate_values[200]
        job = sweep / str(trial.number)
        assert not list(job.glob("runs/*/*/_run.json")) and not (job / "error.log").exists()
