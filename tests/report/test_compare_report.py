"""One report over several results folders, or over a Hydra multirun's jobs."""

import numpy as np
import pandas as pd
import pytest
from shepherd.cli.report import main

from shepherd.harness.store import steps_table, write_json, write_run
from shepherd.report import write_report
from shepherd.report.compare import write_comparison
from shepherd.report.provenance import labels_of

KINDS = {"N3": ("shepherd", [3]), "N7": ("shepherd", [7]), "multi_3_7": ("multi", [3, 7])}


def folder_of(out, alpha, overrides=None, hydra=None, env="waterworld", steps=1000):
    """A results folder of N3, N7 and multi_3_7 (3 seeds each) whose rewards depend on
    `alpha`; its overrides in experiment.json's invocation, or in .hydra/overrides.yaml."""
    record = {"config": {"steps": steps}}
    if overrides is not None:
        record["invocation"] = {"argv": ["shepherd-run", *overrides], "overrides": overrides}
    write_json(out / "experiment.json", record)
    if hydra is not None:
        (out / ".hydra").mkdir(parents=True)
        (out / ".hydra" / "overrides.yaml").write_text("".join(f"- {o}\n" for o in hydra))
    for k, (name, (kind, resolutions)) in enumerate(KINDS.items()):
        for seed in range(3):
            reward = np.zeros(steps, np.float32)
            reward[seed :: int(20 + 10 * k + 40 * alpha)] = 1.0
            reward[seed + 3 :: 97] = -1.0
            success = None if env == "waterworld" else reward > 0
            write_run(
                out,
                name,
                seed,
                steps_table(reward, reward > 0, reward < 0, np.zeros(steps, bool), success),
                {
                    "config": {
                        "env": {"name": env},
                        "agent": {"kind": kind, "resolutions": resolutions, "alpha": alpha},
                        "steps": steps,
                    },
                    "wall_seconds": 1.0,
                    "hash": "x",
                },
            )
    return out


def overrides(alpha):
    return ["experiment=single", f"agent.alpha={alpha}", f"out=outputs/a{alpha}"]


def test_labels_are_the_overrides_that_differ(tmp_path):
    a = folder_of(tmp_path / "a", 0.3, overrides(0.3))
    b = folder_of(tmp_path / "b", 0.5, overrides(0.5))
    assert labels_of([a, b]) == ["agent.alpha=0.3", "agent.alpha=0.5"]  # out= says nothing
    c = folder_of(tmp_path / "c", 0.3, hydra=["agent.alpha=0.3", "+x=1"])  # Hydra's own record
    d = folder_of(tmp_path / "d", 0.3, hydra=["agent.alpha=0.7", "+x=1"])
    assert labels_of([c, d]) == ["agent.alpha=0.3", "agent.alpha=0.7"]
    e = folder_of(tmp_path / "e", 0.3)  # nothing recorded: the folder's name
    assert labels_of([a, e]) == ["a", "e"]
    assert labels_of([a, folder_of(tmp_path / "f", 0.3, overrides(0.3))]) == ["a", "f"]


def test_a_two_folder_report_has_each_folders_own_numbers(tmp_path):
    a = folder_of(tmp_path / "a", 0.3, overrides(0.3))
    b = folder_of(tmp_path / "b", 0.5, overrides(0.5))
    both = write_comparison([a, b], tmp_path / "both", window=50, resamples=300)
    table = pd.read_csv(both / "summary.csv")
    md = (both / "report.md").read_text()
    for folder, label in ((a, "agent.alpha=0.3"), (b, "agent.alpha=0.5")):
        own = write_report(folder, window=50, resamples=300)
        mine = pd.read_csv(own / "summary.csv")
        rows = table[table["composition"].str.startswith(f"{label} / ")].reset_index(drop=True)
        assert rows["composition"].tolist() == [f"{label} / {n}" for n in mine["composition"]]
        pd.testing.assert_frame_equal(
            rows.drop(columns="composition"), mine.drop(columns="composition")
        )
        # the Multi-Shepherd is compared with its own folder's components, as in its report
        line = next(
            x for x in (own / "report.md").read_text().splitlines() if x.startswith("- multi")
        )
        mine_line = line.replace(
            "- multi_3_7 vs N3 + N7", f"- {label} / multi_3_7 vs {label} / N3 + {label} / N7"
        )
        assert mine_line in md
    assert md.count("### agent.alpha=") == 2 and (both / "per_step_reward.svg").exists()


# measured 1.7-2.5 s (two reports); the two-folder test covers the combined report quick
@pytest.mark.slow
def test_a_multirun_folder_reports_its_jobs(tmp_path, capsys):
    root = tmp_path / "multirun" / "2026-01-01_00-00-00"
    for job, alpha in enumerate((0.3, 0.5)):
        folder_of(root / str(job), alpha, hydra=[f"agent.alpha={alpha}", "experiment=single"])
    (root / "2").mkdir()  # a job that died before it wrote
    assert main([str(root), "--resamples", "50"]) == 0
    table = pd.read_csv(root / "report" / "summary.csv")
    assert table["composition"].tolist() == [
        f"agent.alpha={a} / {n}" for a in (0.3, 0.5) for n in ("N3", "N7", "multi_3_7")
    ]
    md = (root / "report" / "report.md").read_text()
    assert f"`{root / '2'}`: a multirun job without runs/" in md


# measured 2.4-3.0 s (two reports); tests/report/test_report.py covers one folder quick
@pytest.mark.slow
def test_one_folder_reports_as_it_always_has(tmp_path):
    a = folder_of(tmp_path / "a", 0.3, overrides(0.3))
    assert main([str(a), "--resamples", "50"]) == 0
    table = pd.read_csv(a / "report" / "summary.csv")
    assert table["composition"].tolist() == ["N3", "N7", "multi_3_7"]
    assert "<h2>Provenance</h2>" in (a / "report" / "report.html").read_text()
    assert main([str(a), "--resamples", "50", "--out", str(tmp_path / "elsewhere")]) == 0
    again = pd.read_csv(tmp_path / "elsewhere" / "summary.csv")
    pd.testing.assert_frame_equal(again, table)


@pytest.mark.parametrize(
    "args,error",
    [
        (["a", "b"], "several results folders need --out DIR"),
        (["a", "nothing", "--out", "r"], "nothing: no such folder"),
        (["a", "empty", "--out", "r"], "empty: not a shepherd results folder (no runs/) nor a"),
        (["a", "maze", "--out", "r"], "the folders differ in their game: waterworld"),
        (["a", "long", "--out", "r"], "the folders differ in their run length: 1000"),
        (["a", "b", "--out", "a/runs/r"], "is inside"),
        (["a", "b", "--out", "."], "holds the results folder"),
        (["a", "b", "--out", "notes"], "holds files and no report.md"),
        (["a", "a", "--out", "r"], "a: given twice"),
        (["a", "b", "--out", "r", "--reach-step", "10"], "--reach-step: for one results folder"),
    ],
)
def test_bad_inputs_exit_2_naming_what_is_wrong(tmp_path, monkeypatch, capsys, args, error):
    monkeypatch.chdir(tmp_path)
    folder_of(tmp_path / "a", 0.3, overrides(0.3))
    folder_of(tmp_path / "b", 0.5, overrides(0.5))
    folder_of(tmp_path / "maze", 0.5, overrides(0.5), env="pointmass")
    folder_of(tmp_path / "long", 0.5, overrides(0.5), steps=1200)
    (tmp_path / "empty").mkdir()
    (tmp_path / "notes").mkdir()
    (tmp_path / "notes" / "mine.txt").write_text("keep me")
    assert main(args + ["--resamples", "20"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("shepherd-report: error: ") and err.count("\n") == 1, err
    assert error in err
    assert (tmp_path / "notes" / "mine.txt").read_text() == "keep me"
    assert not (tmp_path / "r").exists()


@pytest.mark.slow
def test_a_real_multirun_is_reported_by_its_swept_override(tmp_path):
    from helpers import shepherd_run

    swept = ("-m", "agent.alpha=0.3,0.5", "experiment=single", "steps=300", "seeds=2")
    done = shepherd_run(*swept, "workers=1", "report=false", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    (root,) = (tmp_path / "outputs" / "multirun").iterdir()
    assert main([str(root), "--resamples", "50"]) == 0
    table = pd.read_csv(root / "report" / "summary.csv")
    assert table["composition"].tolist() == ["agent.alpha=0.3 / N7", "agent.alpha=0.5 / N7"]
    md = (root / "report" / "report.md").read_text()
    assert f"- Multirun job: 1 of {root.relative_to(tmp_path)}" in md
    assert "alpha: 0.2 -> 0.5" in md
