"""Hyperparameter search: the objective shepherd-run returns to a sweeper, multirun jobs'
folders (.hydra/, error.log), Optuna end to end, and dict overrides of agent.sb3_kwargs."""

import json

import numpy as np
import pytest
import yaml
from hydra.errors import HydraException

from shepherd.harness.compose import compositions
from shepherd.report.objective import ObjectiveError, check_objective, run_value
from tests.helpers import (
    composed,
    is_search,
    search_study,
    shepherd_run,
    shipped_experiments,
    working_dir,
)

OBJECTIVE = {"metric": "reward", "composition": None, "window": 0.1, "target": None}
OBJECTIVE["reach_window"] = 10000


def objective(**changes) -> dict:
    return {**OBJECTIVE, **changes}


def test_run_values_by_hand():
    reward = np.array([0, 1, 0, 0, 1, 1, 0, 1, 1, 1], dtype=np.float64)  # 6 points in 10
    assert run_value(reward, objective()) == 6.0
    # the last 30% of the run: 3 steps, 3 points -> 1,000 per 1,000 steps
    assert run_value(reward, objective(metric="final_rate", window=0.3)) == 1000.0
    # the last half: 5 steps, 4 points
    assert run_value(reward, objective(metric="final_rate", window=0.5)) == 800.0
    # a 2-step window first sums to 2 at steps 5-6: reached at step 6 (1-based)
    reach = objective(metric="steps_to", target=1000.0, reach_window=2)
    assert run_value(reward, reach) == 6.0
    # never reached: the run's length, so a search minimising it prefers runs that get there
    assert run_value(np.zeros(10), reach) == 10.0


@pytest.mark.parametrize(
    "changes, names, needs",
    [
        ({"metric": "score"}, ["N7"], "not one of ['reward', 'final_rate', 'steps_to']"),
        ({"composition": "N9"}, ["N7"], "objective.composition='N9' is not one of ['N7']"),
        ({"window": 0.0}, ["N7"], "objective.window=0.0 must be a share"),
        ({"metric": "steps_to"}, ["N7"], "needs objective.target"),
        ({}, ["N7", "random"], "must name one of the experiment's compositions"),
    ],
)
def test_bad_objectives_are_named(changes, names, needs):
    with pytest.raises(ObjectiveError, match=None) as caught:
        check_objective(objective(**changes), names, required=True)
    assert needs in str(caught.value)


def test_several_compositions_need_a_name_only_when_searching():
    check_objective(objective(), ["N7", "random"], required=False)  # a plain -m grid: fine


TWO = "experiment.compositions=[{preset: shepherd}, {kind: random}]"


@pytest.mark.parametrize(
    "args, error",
    [
        (["objective.metric=rewards"], "objective.metric='rewards' is not one of"),
        (["experiment=search/tune_dqn", "objective.metric=rewards"], "objective.metric='rewards'"),
        (["objective.composition=N99"], "objective.composition='N99' is not one of ['N7']"),
        ([TWO], "must name one of the experiment's compositions ['N7', 'random']"),
        (["objective.metric=reward,rewards"], None),  # swept: each job checks its own
        (["agent.n_step=1,3", "objective.composition=N7"], None),  # N7_n3: names vary
        (["agent.n_step=1,3", "objective.metric=rewards"], "objective.metric='rewards'"),
        ([TWO, "objective.composition=random"], None),
    ],
)
def test_a_search_wide_objective_error_is_found_before_the_first_trial(args, error):
    pytest.importorskip("hydra_plugins.hydra_optuna_sweeper")
    from shepherd.cli.run import multirun_objective_error

    found = multirun_objective_error(["-m", "experiment=search/tune_shepherd", *args])
    assert (found is None) if error is None else (error in found), found
    assert multirun_objective_error(["experiment=search/tune_shepherd", *args]) is None  # no -m


@pytest.mark.slow
def test_a_search_wide_objective_error_exits_2_before_any_trial(tmp_path):
    pytest.importorskip("hydra_plugins.hydra_optuna_sweeper")
    sweep = tmp_path / "sweep"
    args = (
        "-m",
        "experiment=search/tune_ppo",
        "objective.metric=rewards",
        f"hydra.sweep.dir={sweep}",
    )
    result = shepherd_run(*args, cwd=tmp_path)
    assert result.returncode == 2 and result.stderr.count("\n") == 1, result.stderr
    assert "objective.metric='rewards' is not one of" in result.stderr
    assert not sweep.exists()


def _results(folder):
    """(seed -> total reward) of a job folder's only composition."""
    import pandas as pd

    totals = {}
    for path in folder.glob("runs/*/seed=*/steps.parquet"):
        totals[int(path.parent.name.split("=")[1])] = float(pd.read_parquet(path).reward.sum())
    return totals


@pytest.mark.slow
def test_optuna_search_returns_each_jobs_objective(tmp_path):
    pytest.importorskip("hydra_plugins.hydra_optuna_sweeper")
    sweep = tmp_path / "sweep"
    result = shepherd_run(
        "-m",
        "experiment=search/tune_shepherd",
        "steps=400",
        "seeds=2",
        "objective.metric=reward",
        "workers=1",
        "hydra.sweeper.n_trials=3",
        f"hydra.sweep.dir={sweep}",
        cwd=tmp_path,
    )
    assert result.returncode == 0, result.stderr
    best = yaml.safe_load((sweep / "optimization_results.yaml").read_text())
    values = {}
    for job in sorted(p for p in sweep.iterdir() if p.is_dir()):
        overrides = yaml.safe_load((job / ".hydra" / "overrides.yaml").read_text())
        assert any(o.startswith("agent.alpha=") for o in overrides)  # the trial's values
        experiment = json.loads((job / "experiment.json").read_text())
        assert experiment["config"]["first_seed"] == 1000  # tuning seeds, not reported ones
        totals = _results(job)
        assert sorted(totals) == [1000, 1001]
        values[job.name] = np.mean(list(totals.values()))  # objective.metric=reward
    assert len(values) == 3
    assert best["best_value"] == pytest.approx(max(values.values()))
    winner = max(values, key=values.get)
    job_overrides = yaml.safe_load((sweep / winner / ".hydra" / "overrides.yaml").read_text())
    alpha = next(float(o.split("=")[1]) for o in job_overrides if o.startswith("agent.alpha="))
    assert best["best_params"]["agent.alpha"] == pytest.approx(alpha)


@pytest.mark.slow
def test_a_failed_trial_is_one_line_and_its_traceback_stays_in_its_folder(tmp_path):
    pytest.importorskip("hydra_plugins.hydra_optuna_sweeper")
    # a search whose space holds a value the checks refuse (a user's own experiment, from
    # --config-dir, extending the shipped one)
    (tmp_path / "conf" / "experiment").mkdir(parents=True)
    (tmp_path / "conf" / "experiment" / "tune_bad.yaml").write_text(
        "# @package _global_\n"
        "defaults:\n  - search/tune_shepherd\n"
        "hydra:\n  sweeper:\n    params: {agent.velocity_bins: 'choice(3, -2)'}\n"
    )
    sweep = tmp_path / "sweep"
    result = shepherd_run(
        "-m",
        "--config-dir",
        str(tmp_path / "conf"),
        "experiment=tune_bad",
        "steps=300",
        "seeds=1",
        "workers=1",
        "hydra.sweeper.n_trials=4",
        f"hydra.sweep.dir={sweep}",
        cwd=tmp_path,
    )
    failed = sorted(p.parent.name for p in sweep.glob("*/error.log"))
    finished = sorted(p.parent.name for p in sweep.glob("*/experiment.json"))
    assert failed and finished  # with TPE's seed 0 both values are drawn in 4 trials
    assert result.returncode == 1
    assert "Traceback" not in result.stderr
    assert f"shepherd-run: job {failed[0]} failed: agent.velocity_bins" in result.stderr
    assert "velocity_bins" in (sweep / failed[0] / "error.log").read_text()
    best = yaml.safe_load((sweep / "optimization_results.yaml").read_text())
    assert best["best_params"]["agent.velocity_bins"] == 3  # failures are not "best"


@pytest.mark.slow
def test_grid_multirun_goes_on_past_a_failed_job(tmp_path):
    sweep = tmp_path / "sweep"
    result = shepherd_run(
        "-m",
        "experiment=single",
        "steps=200",
        "seeds=1",
        "report=false",
        "agent.alpha=-1,0.3",
        "workers=1",
        f"hydra.sweep.dir={sweep}",
        cwd=tmp_path,
    )
    assert result.returncode == 1
    assert result.stderr.count("\n") <= 3, result.stderr  # one line per failed job + total
    assert "job 0 failed: agent.alpha (composition N7) must be in [0, 1]" in result.stderr
    assert "1 job(s) failed: 0" in result.stderr
    assert "agent.alpha=-1" in (sweep / "0" / "error.log").read_text()
    assert _results(sweep / "1")  # the good job ran after the bad one
    assert "agent.alpha=0.3" in yaml.safe_load(
        (sweep / "1" / ".hydra" / "overrides.yaml").read_text()
    )


@pytest.mark.slow
def test_a_single_run_leaves_no_hydra_folder(tmp_path):
    result = shepherd_run("seeds=1", "steps=50", "report=false", "out=res", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["res"]
    assert not (tmp_path / "res" / ".hydra").exists()


def test_sb3_kwargs_take_a_dict_override():
    """The form conf/agent/dqn.yaml and docs/config.md document, which Hydra used to refuse
    ("Key 'buffer_size' is not in struct") because it merges a dict into the node."""
    cfg = composed("experiment=single", "agent=dqn", "agent.sb3_kwargs={buffer_size: 50000}")
    assert cfg["agent"]["sb3_kwargs"] == {"buffer_size": 50000}
    (spec,) = compositions(cfg)
    assert spec["sb3_kwargs"] == {"buffer_size": 50000}
    dotted = composed("experiment=single", "agent=dqn", "agent.sb3_kwargs.batch_size=128")
    assert dotted["agent"]["sb3_kwargs"] == {"batch_size": 128}
    # other keys stay struct: a typo in the agent is still refused
    with pytest.raises(Exception, match="alpa"):
        composed("agent.alpa=0.3")


@pytest.mark.slow
def test_sb3_kwargs_dict_override_from_the_command_line(tmp_path):
    result = shepherd_run(
        "experiment=single",
        "agent=dqn",
        "agent.sb3_kwargs={buffer_size: 50000}",
        "--cfg",
        "job",
        cwd=tmp_path,
    )
    assert result.returncode == 0, result.stderr
    assert yaml.safe_load(result.stdout)["agent"]["sb3_kwargs"] == {"buffer_size": 50000}


def _no_namespace(name):
    raise ModuleNotFoundError(f"No module named {name.split('.')[0]!r}")


@pytest.mark.parametrize("absent", [lambda name: None, _no_namespace])
def test_a_search_without_its_plugin_says_what_to_install(monkeypatch, absent):
    # without any Hydra plugin the hydra_plugins namespace is missing and find_spec raises
    import importlib.util

    from shepherd.cli.run import missing_sweeper

    real = importlib.util.find_spec
    monkeypatch.setattr(
        importlib.util,
        "find_spec",
        lambda name, *a: absent(name) if name.startswith("hydra_plugins.") else real(name, *a),
    )
    need = "needs its Hydra plugin: python -m pip install 'shepherd-rl[tune]'"
    # the shipped searches pick shepherd's resumable Optuna sweeper (hydra_plugins/)
    assert (
        missing_sweeper(["-m", "experiment=search/tune_dqn"])
        == f"hydra/sweeper=shepherd_optuna {need}"
    )
    assert (
        missing_sweeper(["-m", "hydra/sweeper=optuna", "seeds=2"]) == f"hydra/sweeper=optuna {need}"
    )
    assert missing_sweeper(["-m", "experiment=quick", "seeds=2,4"]) is None
    assert missing_sweeper(["experiment=no_such"]) is None  # Hydra names a missing one itself


def test_sb3_kwargs_stay_a_mapping(tmp_path):
    # Hydra refuses it (shepherd-run exits 2 with it in one line, as with any bad override)
    with working_dir(tmp_path), pytest.raises(HydraException, match="sb3_kwargs"):
        composed("experiment=single", "agent=dqn", "agent.sb3_kwargs=3")
    assert not list(tmp_path.iterdir())  # refused before anything is written


#: every shipped search (conf/experiment/search/tune_*.yaml pick a sweeper): each must keep its
#: sweep dir and store its study there
SEARCHES = [name for name in shipped_experiments() if is_search(name)]
#: the quick loop composes one (a second each); the full suite every one
QUICK_SEARCH = "tune_shepherd"
#: the searches whose study is kept in results/ (results/README.md), not in the sweep folder
REFERENCE_SEARCHES = {"tune_dqn_ego", "tune_ppo_ego"}
SEARCHES = [s if s == QUICK_SEARCH else pytest.param(s, marks=pytest.mark.slow) for s in SEARCHES]


@pytest.mark.parametrize("name", SEARCHES)
def test_each_search_keeps_its_own_sweep_dir_and_stores_its_study_there(name):
    pytest.importorskip("hydra_plugins.hydra_optuna_sweeper")
    from omegaconf import OmegaConf

    from tests.helpers import search_config

    cfg = search_config(name)
    # conf/config.yaml's own hydra.sweep.dir (outputs/multirun/<date>) does not win
    name = name.split("/")[-1]  # search/tune_shepherd writes to outputs/tune_shepherd
    assert OmegaConf.select(cfg, "hydra.sweep.dir") == f"outputs/{name}"
    # the deep searches outlast a sitting: their study accumulates in the repository
    home = "results" if name in REFERENCE_SEARCHES else "outputs"
    assert OmegaConf.select(cfg, "hydra.sweeper.storage") == f"sqlite:///{home}/{name}/study.db"
    assert OmegaConf.select(cfg, "hydra.sweeper.study_name") == name
    assert OmegaConf.select(cfg, "hydra.sweeper._target_").endswith("StudySweeper")
    pruner = OmegaConf.select(cfg, "hydra.sweeper.pruner")
    if name in REFERENCE_SEARCHES:  # the long ones prune (docs/searches.md), as RL Zoo's
        import optuna
        from hydra.utils import instantiate

        assert isinstance(instantiate(pruner), optuna.pruners.MedianPruner)
        assert OmegaConf.select(cfg, "hydra.sweeper.report_every") == 10000
    else:
        assert pruner is None


def _alpha(job) -> float:
    overrides = yaml.safe_load((job / ".hydra" / "overrides.yaml").read_text())
    return next(float(o.split("=")[1]) for o in overrides if o.startswith("agent.alpha="))


@pytest.mark.slow
def test_a_stopped_search_resumes_with_the_same_command(tmp_path):
    pytest.importorskip("hydra_plugins.hydra_optuna_sweeper")
    from optuna.trial import TrialState

    sweep = tmp_path / "sweep"
    search = (
        "-m",
        "experiment=search/tune_shepherd",
        "steps=300",
        "seeds=2",
        "workers=1",
        f"hydra.sweep.dir={sweep}",
    )
    first = shepherd_run(*search, "hydra.sweeper.n_trials=2", cwd=tmp_path)
    assert first.returncode == 0, first.stderr
    assert "\x1b[" not in first.stdout + first.stderr  # no colour codes in a redirected log
    frame = search_study(sweep).trials_dataframe()
    assert list(frame.number) == [0, 1] and set(frame.state) == {"COMPLETE"}
    # a search stopped in the middle of trial 2 (its process killed): RUNNING for ever,
    # with one of its two seeds finished in its job folder
    stopped = search_study(sweep).ask()
    stopped_alpha = stopped.suggest_float("agent.alpha", 0.05, 0.6)
    values = {  # the rest of conf/experiment/search/tune_shepherd.yaml's space
        "agent.alpha": stopped_alpha,
        "agent.gamma": stopped.suggest_float("agent.gamma", 0.5, 0.99),
        "agent.epsilon": stopped.suggest_float("agent.epsilon", 0.0, 0.2),
        "agent.red_weight": stopped.suggest_float("agent.red_weight", -1.0, 0.0),
        "agent.velocity_bins": stopped.suggest_categorical("agent.velocity_bins", [1, 3, 5]),
    }
    job = [a for a in search[1:-1] if a != "seeds=2"] + [f"{k}={v}" for k, v in values.items()]
    half = shepherd_run(*job, "seeds=1", f"out={sweep / '2'}", cwd=tmp_path)
    assert half.returncode == 0, half.stderr
    again = shepherd_run(*search, "hydra.sweeper.n_trials=3", cwd=tmp_path)
    assert again.returncode == 0, again.stderr
    # trial 3 redoes trial 2 in its folder: the finished seed is skipped, the other runs
    assert "1 run(s) already done, 1 to run" in again.stdout + again.stderr
    trials = search_study(sweep).get_trials()
    assert [t.state for t in trials] == [TrialState.COMPLETE] * 2 + [
        TrialState.FAIL,
        TrialState.COMPLETE,
    ]
    assert trials[2].user_attrs == {"stopped": True}
    # the stopped trial's values again, as trial 3: n_trials=3 counts the study's trials
    assert trials[3].params["agent.alpha"] == pytest.approx(stopped_alpha)
    # each job folder is its trial's: <sweep>/<n> ran trial n's values
    assert sorted(p.name for p in sweep.iterdir() if p.is_dir()) == ["0", "1", "3"]
    for trial in (trials[0], trials[1], trials[3]):
        assert _alpha(sweep / str(trial.number)) == pytest.approx(trial.params["agent.alpha"])
    # the same command once more: the study has its 3 trials, nothing runs
    done = shepherd_run(*search, "hydra.sweeper.n_trials=3", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert len(search_study(sweep).trials) == 4 and "Launching" not in done.stdout


@pytest.mark.slow
def test_a_second_search_of_a_sweep_folder_is_refused_in_one_line(tmp_path):
    pytest.importorskip("hydra_plugins.hydra_optuna_sweeper")
    from shepherd.harness.lock import folder_lock

    sweep = tmp_path / "sweep"
    with folder_lock(sweep, "shepherd-run -m (a search)"):
        result = shepherd_run(
            "-m", "experiment=search/tune_shepherd", f"hydra.sweep.dir={sweep}", cwd=tmp_path
        )
    assert result.returncode == 2, result.stderr
    assert "Traceback" not in result.stderr
    assert result.stderr.startswith("shepherd-run: error: ") and str(sweep) in result.stderr
    assert not (sweep / "study.db").exists() and not (sweep / "0").exists()


# measured 2.8-3.5 s (two Optuna searches)
@pytest.mark.slow
def test_a_resumed_search_does_not_draw_its_first_trials_again():
    optuna = pytest.importorskip("optuna")
    sweeper = pytest.importorskip("hydra_plugins.shepherd_optuna.study_sweeper")

    def draws(reseed_at):
        sampler = optuna.samplers.TPESampler(seed=0)
        if reseed_at is not None:
            sweeper.reseed(sampler, 0, reseed_at)
        study = optuna.create_study(sampler=sampler)
        return [study.ask().suggest_float("x", 0, 1) for _ in range(3)]

    fresh = draws(None)
    assert draws(0) == fresh  # a new study: seeded as configured
    assert draws(5) != fresh and draws(5) == draws(5)  # resumed: new, and reproducible
