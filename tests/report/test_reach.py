"""Steps to reach a reference rate: hand-computed windows, reference rates and report tables."""

import numpy as np
import pandas as pd
import pytest
from helpers import in_process

from shepherd.harness.store import StoreError, steps_table, write_json, write_run
from shepherd.report import write_report
from shepherd.report.reach import first_reach, reference_rate, window_sums


def catches(t: int, start: int, every: int) -> np.ndarray:
    """(t,) rewards: +1 at steps start + every - 1, start + 2 every - 1, ... (0-based)."""
    reward = np.zeros(t, np.float32)
    reward[start + every - 1 :: every] = 1.0
    return reward


def test_window_sums_by_hand():
    assert window_sums(np.array([1.0, 0.0, 2.0, 0.0]), 2).tolist() == [1.0, 2.0, 2.0]
    assert window_sums(np.array([1.0, 0.0, 2.0]), 3).tolist() == [3.0]


def test_reference_rate_averages_the_window_up_to_the_step_over_runs():
    a = np.array([0, 0, 1, 1, 0, 0], float)  # steps 3-4 (1-based): 2 points in 2 steps
    b = np.array([0, 0, 0, 1, 5, 5], float)  # steps 3-4: 1 point
    assert reference_rate([a, b], step=4, window=2) == pytest.approx((1.0 + 0.5) / 2)
    with pytest.raises(ValueError, match="at least the window"):
        reference_rate([a], step=1, window=2)
    with pytest.raises(ValueError, match="at most the runs' length 6"):
        reference_rate([a], step=7, window=2)


def test_first_reach_is_the_first_full_window_at_the_rate():
    reward = catches(2000, 300, 10)  # catches at 309, 319, ...: 10 per 100 steps from 399
    assert first_reach(reward, 0.1, 100) == 400.0
    assert np.isnan(first_reach(reward, 0.1001, 100))  # never
    assert np.isnan(first_reach(np.ones(50), 0.0, 100))  # shorter than one window
    # exactly at the rate counts, also when the rate is a rounded mean
    assert first_reach(np.full(30, 0.1), np.mean([0.1] * 3), 10) == 10.0


@pytest.fixture
def folder(tmp_path):
    write_json(tmp_path / "experiment.json", {"config": {"steps": 2000}})
    for seed in range(3):
        write_run(
            tmp_path,
            "ref",
            seed,
            steps_table(catches(2000, 0, 10), *[np.zeros(2000)] * 3),
            {
                "config": {"agent": {"kind": "multi", "resolutions": [3]}},
                "hash": "x",
                "wall_seconds": 1.0,
            },
        )
    # seed 0 reaches at step 400, seed 1 at 600; seed 2 plays at half the rate: never
    slow = [catches(2000, 300, 10), catches(2000, 500, 10), catches(2000, 0, 20)]
    for seed, reward in enumerate(slow):
        write_run(
            tmp_path,
            "slow",
            seed,
            steps_table(reward, *[np.zeros(2000)] * 3),
            {"config": {"agent": {"kind": "dqn"}}, "hash": "x", "wall_seconds": 1.0},
        )
    return tmp_path


@pytest.mark.slow
def test_report_tables_steps_to_reach_by_hand(folder):
    out = write_report(
        folder,
        window=100,
        points=50,
        resamples=300,
        reach={"reference": "ref", "step": 1000, "window": 100},
    )
    table = pd.read_csv(out / "reach.csv").set_index("composition")
    assert table.loc["slow", ["seeds", "reached"]].tolist() == [3, 2]
    assert table.loc["slow", "steps_mean"] == 500.0
    assert table.loc["slow", ["steps_min", "steps_max"]].tolist() == [400.0, 600.0]
    assert 400.0 <= table.loc["slow", "ci_low"] < table.loc["slow", "ci_high"] <= 600.0
    # the reference reaches its own rate at its first full window
    assert table.loc["ref", ["reached", "steps_mean", "budget"]].tolist() == [3, 100.0, 2000]
    md = (out / "report.md").read_text()
    assert "## Steps to reach ref's rate at step 1,000" in md
    assert "100.00 points per 1,000 steps" in md and "trailing 100-step" in md
    assert "Steps to reach ref" in (out / "report.html").read_text()


@pytest.mark.slow
def test_the_experiments_reach_options_are_used_and_can_be_overridden(folder):
    write_json(
        folder / "experiment.json",
        {
            "config": {
                "steps": 2000,
                "experiment": {"reach": {"reference": "ref", "step": 1000, "window": 100}},
            }
        },
    )
    out = write_report(folder, window=100, points=50, resamples=100)
    assert pd.read_csv(out / "reach.csv").set_index("composition").loc["slow", "reached"] == 2
    # a 200-step window: seed 0 first holds 20 catches in 200 steps at step 500
    out = write_report(folder, window=100, points=50, resamples=100, reach={"window": 200})
    assert pd.read_csv(out / "reach.csv").set_index("composition").loc["slow", "steps_min"] == 500
    # an experiment's reference step past a short run's end is a note, not a failed report
    (out / "reach.csv").unlink()
    out = write_report(folder, window=100, points=50, resamples=100, reach={"step": 5000})
    assert "Not computed: reach: the reference step 5000" in (out / "report.md").read_text()
    assert not (out / "reach.csv").exists()


@pytest.mark.slow
def test_no_reference_no_table_and_bad_references_are_named(folder):
    out = write_report(folder, window=100, points=50, resamples=100)
    assert not (out / "reach.csv").exists()
    assert "Steps to reach" not in (out / "report.md").read_text()
    with pytest.raises(
        StoreError, match="'nosuch' has no valid runs.*compositions: \\['ref', 'slow'\\]"
    ):
        write_report(folder, resamples=100, reach={"reference": "nosuch"})
    with pytest.raises(StoreError, match="reach: the reference step 5000"):
        write_report(folder, resamples=100, reach={"reference": "ref", "step": 5000, "window": 100})


def test_cli_reach_options(folder):
    args = [
        folder,
        "--resamples",
        "100",
        "--window",
        "100",
        "--reach-reference",
        "ref",
        "--reach-step",
        "1000",
        "--reach-window",
        "100",
    ]
    result = in_process("report", *args)
    assert result.returncode == 0, result.stderr
    assert (
        pd.read_csv(folder / "report" / "reach.csv")
        .set_index("composition")
        .loc["slow", "steps_mean"]
        == 500.0
    )
    bad = in_process("report", *args[:-1], "0")
    assert bad.returncode == 2 and "--reach-window must be a positive integer" in bad.stderr


@pytest.mark.parametrize(
    "override,match",
    [
        ("experiment.reach.window=0", "experiment.reach.window must be a positive integer"),
        ("experiment.reach.step=-1", "experiment.reach.step must be a positive integer"),
        ("experiment.reach.window=60000", r"window \(60000\) must be at most .*step \(50000\)"),
    ],
)
def test_bad_reach_options_are_refused_by_name(override, match):
    from helpers import config

    from shepherd.harness.schema import ConfigError

    with pytest.raises(ConfigError, match=match):
        config(override)
