"""Reports from results folders: values, figures, the sum of components, what is left out."""

import json

import numpy as np
import pandas as pd
import pytest
from helpers import in_process, shepherd

from shepherd.harness.store import StoreError, run_dir, steps_table, write_json, write_run
from shepherd.report import load, write_report


def agent_config(kind, resolutions=None):
    return {"agent": {"kind": kind, "resolutions": resolutions or []}, "steps": 2000}


def fake_run(out, agent, seed, reward, config, resets=()):
    t = len(reward)
    reset = np.zeros(t, bool)
    reset[list(resets)] = True
    green = (np.asarray(reward) > 0).astype(np.int8)
    red = (np.asarray(reward) < 0).astype(np.int8)
    write_run(
        out,
        agent,
        seed,
        steps_table(reward, green, red, reset),
        {"config": config, "wall_seconds": 1.5, "hash": "x"},
    )


@pytest.fixture
def folder(tmp_path):
    write_json(tmp_path / "experiment.json", {"config": {"steps": 2000}})
    every = {"N3": 100, "N7": 50, "N23": 40, "multi_3_7_23": 10, "random": 0}  # 20, 40, 50, 200
    kinds = {
        "N3": ("shepherd", [3]),
        "N7": ("shepherd", [7]),
        "N23": ("shepherd", [23]),
        "multi_3_7_23": ("multi", [3, 7, 23]),
        "random": ("random", []),
    }
    for name, step in every.items():
        for seed in range(3):
            reward = np.zeros(2000, np.float32)
            if step:
                reward[step - 1 :: step] = 1.0  # one catch every `step` steps
            reward[seed] += -1.0 * (seed == 2)
            fake_run(
                tmp_path,
                name,
                seed,
                reward,
                agent_config(*kinds[name]),
                resets=[500 + seed] if name == "multi_3_7_23" else [],
            )
    return tmp_path


@pytest.mark.slow
def test_table_values_by_hand(folder):
    out = write_report(folder, window=100, points=50, resamples=300)
    table = pd.read_csv(out / "summary.csv").set_index("composition")
    # N7: 40 catches per run; seed 2 also loses one point -> totals 40, 40, 39
    assert table.loc["N7", "total_reward"] == pytest.approx((40 + 40 + 39) / 3)
    assert table.loc["N7", "ci_low"] >= 39 and table.loc["N7", "ci_high"] <= 40
    assert table.loc["N7", "seeds"] == 3
    # last 10% = 200 steps holding 4 of the catches: 20 per 1000 steps
    assert table.loc["N7", "reward_per_1000_last_10pct"] == pytest.approx(20.0)
    assert table.loc["multi_3_7_23", "board_resets"] == 1
    assert table.loc["multi_3_7_23", "steps_to_first_reset"] == pytest.approx(502.0)
    assert np.isnan(table.loc["N3", "steps_to_first_reset"])
    assert table.loc["N23", "wall_seconds"] == 1.5
    for name in ("report.md", "report.html", "cumulative_reward.png", "per_step_reward.png"):
        assert (out / name).stat().st_size > 0
    html = (out / "report.html").read_text()
    assert "data:image/png;base64," in html and "<table" in html


def test_multishepherd_is_compared_with_the_sum_of_its_components(folder):
    out = write_report(folder, window=100, points=50, resamples=300)
    md = (out / "report.md").read_text()
    # multi: 200, 200, 199; components per seed 20 + 40 + 50 = 110 (107 for seed 2)
    line = next(x for x in md.splitlines() if x.startswith("- multi_3_7_23 vs"))
    assert "N3 + N7 + N23" in line
    multi = (200 + 200 + 199) / 3
    parts = (50 + 50 + 49) / 3 + (40 + 40 + 39) / 3 + (20 + 20 + 19) / 3
    assert f"{multi - parts:+.1f}" in line
    assert "probability of improvement 1.00" in line
    # last 200 steps: multi 20 catches (100 per 1,000 steps); N3 2, N7 4, N23 5 (55)
    assert "last 10% of the steps +45.0 (95% CI +45.0 to +45.0)" in line


@pytest.mark.slow
def test_bootstrap_makes_reports_reproducible(folder):
    first = (write_report(folder, resamples=200) / "summary.csv").read_bytes()
    assert (write_report(folder, resamples=200) / "summary.csv").read_bytes() == first


def as_written_before_checksums(out, agent, seed):
    """Drop _run.json's sha256, as in runs written before it was recorded: the schema and
    row checks still hold for them."""
    path = run_dir(out, agent, seed) / "_run.json"
    meta = json.loads(path.read_text())
    del meta["steps_sha256"], meta["steps_rows"]
    path.write_text(json.dumps(meta))


def test_bad_files_are_left_out_with_their_reason(folder):
    import pyarrow as pa
    import pyarrow.parquet as pq

    for agent in ("N3", "N7", "N23"):
        as_written_before_checksums(folder, agent, 0)
    (run_dir(folder, "N3", 0) / "steps.parquet").write_bytes(b"not parquet at all")
    pq.write_table(pa.table({"step": np.arange(2000)}), run_dir(folder, "N7", 0) / "steps.parquet")
    pq.write_table(
        steps_table(*np.zeros((3, 1500)), np.zeros(1500, bool)),
        run_dir(folder, "N23", 0) / "steps.parquet",
    )
    (run_dir(folder, "random", 1) / "_run.json").unlink()
    loaded = load(folder, 100, 50)
    reasons = {p.split("runs/")[1]: why for p, why in loaded.left_out}
    assert reasons["agent=N3/seed=0"].startswith("steps.parquet: not a readable Parquet file")
    assert "missing column(s)" in reasons["agent=N7/seed=0"]
    assert "1500 rows where the run's config has 2000 steps" in reasons["agent=N23/seed=0"]
    assert "unfinished" in reasons["agent=random/seed=1"]
    assert len(loaded.runs) == 15 - 4
    md = (write_report(folder, resamples=100) / "report.md").read_text()
    assert "## Left out" in md and "agent=N23/seed=0" in md


def test_a_foreign_file_under_runs_is_listed(folder):
    import shutil

    foreign = folder / "runs" / "foreign.parquet"  # directly under runs/, in no run folder
    shutil.copy(run_dir(folder, "N7", 0) / "steps.parquet", foreign)
    reasons = dict(load(folder, 100, 50).left_out)
    assert reasons[str(foreign)].startswith("not a run's steps file")
    md = (write_report(folder, resamples=100) / "report.md").read_text()
    assert f"- `{foreign}`: not a run's steps file" in md.split("## Left out")[1]


def test_a_changed_or_swapped_steps_file_fails_its_checksum(folder):
    n7 = run_dir(folder, "N7", 1) / "steps.parquet"
    n7.write_bytes((run_dir(folder, "N7", 2) / "steps.parquet").read_bytes())  # swapped
    reasons = dict(load(folder, 100, 50).left_out)
    assert "sha256 is not the one _run.json recorded" in reasons[str(n7.parent)]


def test_a_folder_without_runs_is_an_error(tmp_path):
    with pytest.raises(StoreError, match="no runs"):
        load(tmp_path)
    result = in_process("report", tmp_path)
    assert result.returncode == 2 and "no runs" in result.stderr


@pytest.mark.parametrize(
    "args, error",
    [
        (["--seed", "-1"], "--seed must be an integer >= 0 (the bootstrap's seed), got -1"),
        (["--window", "0"], "--window must be a positive integer, got 0"),
    ],
)
def test_a_bad_option_is_one_line_and_exit_2(folder, capsys, args, error):
    from shepherd.cli.report import main

    assert main([str(folder), *args]) == 2
    assert capsys.readouterr().err == f"shepherd-report: error: {error}\n"
    assert not (folder / "report").exists()


@pytest.mark.slow
def test_cli_writes_the_report(folder):
    # the command's exit 0, in a shell (its refusals are tested in this process)
    result = shepherd("report", folder, "--resamples", "100", cwd=folder)
    assert result.returncode == 0, result.stderr
    assert (folder / "report" / "report.html").exists()


def test_wrong_column_types_are_named(folder):
    import pyarrow as pa
    import pyarrow.parquet as pq

    table = steps_table(np.zeros(2000), np.zeros(2000), np.zeros(2000), np.zeros(2000, bool))
    table = table.set_column(1, "reward", pa.array(np.zeros(2000), pa.float64()))
    as_written_before_checksums(folder, "N7", 2)
    pq.write_table(table, run_dir(folder, "N7", 2) / "steps.parquet")
    reasons = dict(load(folder, 100, 50).left_out)
    why = next(w for p, w in reasons.items() if "agent=N7/seed=2" in p)
    assert "reward is double, expected float" in why


def test_names_and_paths_are_escaped_in_html(tmp_path):
    folder = tmp_path / "<b>x&y"
    write_json(folder / "experiment.json", {"config": {"steps": 2000}})
    fake_run(folder, "N7", 0, np.zeros(2000, np.float32), agent_config("shepherd", [7]))
    page = (write_report(folder, resamples=50) / "report.html").read_text()
    assert "&lt;b&gt;x&amp;y" in page and "<b>x" not in page
