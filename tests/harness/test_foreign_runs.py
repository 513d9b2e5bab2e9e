"""A run copied into a results folder of another game or experiment is left out, with the
reason, by `read_results` and by the report, never pooled with the folder's own runs."""

import json
import shutil

import pytest
from helpers import config, quiet

from shepherd.harness.store import read_results, scan_folder
from shepherd.harness.sweep import run_sweep
from shepherd.report.load import load

#: one worker runs this module, so its module-scoped fixture is built once
pytestmark = pytest.mark.xdist_group("test_foreign_runs")

QUICK = "experiment.compositions=[{kind: random, name: rnd}]"


def sweep(tmp_path, name: str, *overrides) -> dict:
    cfg = config("steps=200", "seeds=1", "workers=1", "report=false", *overrides)
    out = tmp_path / name
    outcome = run_sweep({**cfg, "out": str(out)}, out, echo=quiet)
    assert outcome.finished and not outcome.failed
    return out


@pytest.fixture(scope="module")
def folders(tmp_path_factory):
    """A WaterWorld folder, a goal-task folder (pointmass) and a second WaterWorld
    experiment of the same game and run length, each with one run of `rnd`, seed 0."""
    tmp = tmp_path_factory.mktemp("foreign")
    water = sweep(tmp, "water", QUICK)
    goal = sweep(tmp, "goal", "env=pointmass", "experiment=single", "agent=random", "agent.name=g")
    other = sweep(tmp, "other", QUICK, "experiment.name=another")
    return water, goal, other


def copy_run(source, name: str, into):
    target = into / "runs" / f"agent={name}"
    shutil.copytree(source / "runs" / f"agent={name}", target)
    return target / "seed=0"


@pytest.mark.slow
def test_a_goal_run_copied_into_a_waterworld_folder_is_left_out_with_why(folders, tmp_path):
    water, goal, _ = folders
    out = tmp_path / "water"
    shutil.copytree(water, out)
    copied = copy_run(goal, "g", out)
    frame = read_results(out)
    assert set(frame.agent) == {"rnd"} and len(frame) == 200
    ((path, why),) = frame.attrs["left_out"]
    assert path == str(copied) and "another game" in why and "pointmass" in why
    loaded = load(out)
    assert [r.agent for r in loaded.runs] == ["rnd"]
    assert [p for p, _ in loaded.left_out] == [str(copied)]


def test_a_run_of_another_experiment_is_left_out_even_of_the_same_game(folders, tmp_path):
    water, _, other = folders
    out = tmp_path / "water"
    shutil.copytree(water, out)
    shutil.rmtree(out / "runs" / "agent=rnd")
    copied = copy_run(other, "rnd", out)
    found = scan_folder(out)
    assert found.runs == [] and found.left_out == [(str(copied), found.left_out[0][1])]
    assert "experiment 'another'" in found.left_out[0][1]


# measured 2.4-3.4 s (a report); test_report.py's left-out tests cover the section quick
@pytest.mark.slow
def test_the_report_lists_the_copied_run_under_left_out(folders, tmp_path):
    from shepherd.report.write import write_report

    water, goal, _ = folders
    out = tmp_path / "water"
    shutil.copytree(water, out)
    copy_run(goal, "g", out)
    write_report(out)
    text = (out / "report" / "report.md").read_text()
    left = text.split("## Left out")[1]
    assert "agent=g/seed=0" in left and "another game" in left
    summary = (out / "report" / "summary.csv").read_text()
    assert "rnd" in summary and "\ng," not in summary


def test_runs_recorded_before_the_experiment_name_are_judged_by_game(folders, tmp_path):
    water, _, _ = folders
    out = tmp_path / "water"
    shutil.copytree(water, out)
    record = out / "runs" / "agent=rnd" / "seed=0" / "_run.json"
    meta = json.loads(record.read_text())
    assert meta.pop("experiment") == "quick"
    record.write_text(json.dumps(meta))
    assert [r.agent for r in scan_folder(out).runs] == ["rnd"]
