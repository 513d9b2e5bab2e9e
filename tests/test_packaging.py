"""The package as a user installs it: the wheel's contents, and a user's own config folder
added with Hydra's --config-dir. (.ci/wheel installs the wheel into a fresh venv and runs
the commands from an empty folder.)"""

from __future__ import annotations

import json
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest
from helpers import composed, shepherd_run, working_dir
from hydra.errors import HydraException

ROOT = Path(__file__).resolve().parents[1]

EXPERIMENT = """\
# @package _global_
defaults:
  - override /agent: fast
experiment:
  name: fine
  compositions:
    - {resolutions: [5]}
seeds: 1
steps: 300
"""

AGENT = """\
defaults:
  - shepherd
  - _self_
alpha: 0.5
"""


@pytest.mark.slow
def test_a_users_config_dir_adds_experiments_and_agent_presets(tmp_path):
    mine = tmp_path / "mine"
    (mine / "experiment").mkdir(parents=True)
    (mine / "agent").mkdir()
    (mine / "experiment" / "fine.yaml").write_text(EXPERIMENT)
    (mine / "agent" / "fast.yaml").write_text(AGENT)
    result = shepherd_run("--config-dir", str(mine), "experiment=fine", "workers=1", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    run = json.loads((tmp_path / "outputs/fine/runs/agent=N5/seed=0/_run.json").read_text())
    # the user's preset over the shipped one: its own alpha, the shipped Shepherd's rest
    agent = run["config"]["agent"]
    assert (agent["alpha"], agent["velocity_bins"], agent["resolutions"]) == (0.5, 3, [5])


def test_a_missing_experiment_in_a_config_dir_names_it(tmp_path):
    # --config-dir is Hydra's hydra.searchpath; shepherd-run exits 2 with Hydra's message
    (tmp_path / "mine" / "experiment").mkdir(parents=True)
    with working_dir(tmp_path), pytest.raises(HydraException, match="experiment/absent"):
        composed(f"hydra.searchpath=[file://{tmp_path / 'mine'}]", "experiment=absent")
    assert not (tmp_path / "outputs").exists()


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> zipfile.ZipFile:
    out = tmp_path_factory.mktemp("wheel")
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "-q"] + ["-w", str(out), str(ROOT)],
        check=True,
        capture_output=True,
    )
    (path,) = out.glob("shepherd_rl-*.whl")
    return zipfile.ZipFile(path)


@pytest.mark.slow
def test_the_wheel_ships_configs_and_commands_inside_the_package(wheel):
    names = set(wheel.namelist())
    tops = {n.split("/")[0] for n in names}
    # and the resumable Optuna sweeper, where Hydra looks for plugins
    assert tops == {"shepherd", "hydra_plugins", next(t for t in tops if t.endswith(".dist-info"))}
    assert "hydra_plugins/shepherd_optuna/study_sweeper.py" in names
    assert "hydra_plugins/__init__.py" not in names  # a namespace, shared with other plugins
    shipped = {n.removeprefix("shepherd/conf/") for n in names if n.endswith(".yaml")}
    in_repo = {str(p.relative_to(ROOT / "conf")) for p in (ROOT / "conf").rglob("*.yaml")}
    assert shipped == in_repo
    for command in ("run", "report", "watch", "demo"):
        assert f"shepherd/cli/{command}.py" in names
    entry_points = wheel.read(next(n for n in names if n.endswith("entry_points.txt"))).decode()
    assert "shepherd-run = shepherd.cli.run:main" in entry_points


@pytest.mark.slow
def test_the_wheel_states_its_license(wheel):
    names = wheel.namelist()
    metadata = wheel.read(next(n for n in names if n.endswith("METADATA"))).decode()
    assert "License-Expression: MIT" in metadata
    license_text = wheel.read(next(n for n in names if n.endswith("licenses/LICENSE"))).decode()
    assert license_text == (ROOT / "LICENSE").read_text()
