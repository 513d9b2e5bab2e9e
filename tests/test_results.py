"""The reference runs kept in results/ (results/README.md): every run verifies (its
checksum and rows) and is still a run its experiment's config plans, by hash, so a change
that would orphan them fails here rather than on the next sitting that extends them."""

from pathlib import Path

import pytest
from shepherd.conf import experiment_choice

from shepherd.harness.plan import plan
from shepherd.harness.schema import ConfigError
from shepherd.harness.store import read_experiment, scan_folder
from tests.helpers import config

RESULTS = Path(__file__).resolve().parents[1] / "results"
FOLDERS = sorted(p for p in RESULTS.glob("*") if (p / "runs").is_dir())


def test_the_repository_keeps_reference_runs():
    assert FOLDERS, f"no results folders under {RESULTS}"


@pytest.mark.parametrize("folder", FOLDERS, ids=lambda p: p.name)
def test_every_reference_run_verifies_and_is_still_planned(folder):
    found = scan_folder(folder)
    # a sweep extending the folder may hold an unfinished run (left out, not damaged)
    assert found.runs and not found.damaged and not found.strays, found.left_out
    name = read_experiment(folder)["config"]["experiment"]["name"]
    seeds = max(run.seed for run in found.runs) + 1
    try:
        cfg = config(f"experiment={experiment_choice(name)}", "first_seed=0", f"seeds={seeds}")
    except ConfigError as err:  # its compositions need an extra not installed here
        if "pip install" not in str(err):
            raise
        pytest.skip(str(err))
    # the sweep's own plan, as the command that extends the folder makes it: every stored
    # run is done (same config, same run hash), none is to be removed or redone
    planned = plan(cfg, folder)
    stored = {f"agent={run.agent}/seed={run.seed}" for run in found.runs}
    assert stored <= set(planned.done)
    assert not planned.wipe and not planned.remove and not planned.redo


STUDIES = sorted(p for p in RESULTS.glob("*") if (p / "study.db").is_file())


@pytest.mark.parametrize("folder", STUDIES, ids=lambda p: p.name)
def test_every_kept_study_is_the_one_its_search_resumes(folder):
    optuna = pytest.importorskip("optuna")
    pytest.importorskip("hydra_plugins.hydra_optuna_sweeper")
    from omegaconf import OmegaConf

    from tests.helpers import search_config

    cfg = search_config(experiment_choice(folder.name))
    # the search's own storage and name (the command in results/CONTENTS.md resumes it)
    storage = OmegaConf.select(cfg, "hydra.sweeper.storage")
    assert storage == f"sqlite:///results/{folder.name}/study.db"
    assert OmegaConf.select(cfg, "hydra.sweeper.study_name") == folder.name
    study = optuna.load_study(study_name=folder.name, storage=f"sqlite:///{folder}/study.db")
    swept = set(OmegaConf.select(cfg, "hydra.sweeper.params"))
    for trial in study.get_trials(deepcopy=False):
        assert set(trial.params) <= swept, trial.number  # a trial of this search's space
