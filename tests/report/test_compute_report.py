"""Compute on the report's axis: the core-seconds columns, the core-seconds to reach a bar
and the figures against core-seconds, from hand-written compute records."""

import json

import numpy as np
import pandas as pd
import pytest
from test_goal_report import N5, T, env
from test_goal_report import write as write_goal_run

from shepherd.harness.store import run_dir, steps_table, write_json, write_run
from shepherd.report import write_report
from shepherd.report.compute import of_run, short
from shepherd.report.compute_figures import on_grid

#: one worker runs this module, so its module-scoped fixture is built once
pytestmark = pytest.mark.xdist_group("test_compute_report")

STEPS = 2000
MACHINE = {"cpu": "Test CPU 3000", "logical_cores": 8, "torch_threads": None}
OTHER = {"cpu": "Other CPU", "logical_cores": 4, "torch_threads": 2}
#: N7's agent seconds per 1,000-step window, per seed
N7_AGENT = [[2.0, 4.0], [3.0, 1.0], [1.0, 2.0]]
#: N7's seeds start catching at these steps (0-based): one catch every 10 steps after
ONSETS = [900, 1100, 1400]


def record(agent, env, machine=MACHINE):
    return {
        "window": 1000,
        "agent_cpu_seconds": agent,
        "env_cpu_seconds": env,
        "runs_in_batch": 1,
        "clock": "process CPU time",
        "machine": machine,
    }


def water_run(folder, agent, seed, reward, resolutions, compute=None):
    reward = np.asarray(reward, np.float32)
    meta = {
        "config": {"agent": {"kind": "shepherd", "resolutions": resolutions}, "steps": STEPS},
        "wall_seconds": 1.0,
        "hash": "x",
    }
    if compute is not None:
        meta["compute"] = compute
    t = len(reward)
    write_run(
        folder,
        agent,
        seed,
        steps_table(reward, (reward > 0).astype(np.int8), np.zeros(t, np.int8), np.zeros(t, bool)),
        meta,
    )


def every_tenth(onset=0):
    reward = np.zeros(STEPS, np.float32)
    reward[onset + 9 :: 10] = 1.0
    return reward


def make_folder(tmp_path):
    """ref: a catch every 10 steps (0.1 per step, its rate at step 2,000); N7's seeds catch
    as often from ONSETS on, so a 100-step window first holds ref's rate at step onset +
    100: 1,000, 1,200 and 1,500. `old` was written before compute was recorded, `half` has
    a record for one of its two runs."""
    write_json(tmp_path / "experiment.json", {"config": {"steps": STEPS}})
    for seed in range(2):
        water_run(tmp_path, "ref", seed, every_tenth(), [3], record([0.5, 0.5], [0.1, 0.1], OTHER))
        water_run(tmp_path, "old", seed, every_tenth(), [23])
        water_run(
            tmp_path,
            "half",
            seed,
            every_tenth(),
            [13],
            record([1.0, 1.0], [0.1, 0.1]) if seed == 0 else None,
        )
    for seed, (agent, onset) in enumerate(zip(N7_AGENT, ONSETS)):
        water_run(tmp_path, "N7", seed, every_tenth(onset), [7], record(agent, [0.2, 0.4]))
    return tmp_path


@pytest.fixture
def folder(tmp_path):
    return make_folder(tmp_path)


@pytest.fixture(scope="module")
def out(tmp_path_factory):
    """The report of `make_folder`'s folder, written once for the tests that only read it."""
    return report(make_folder(tmp_path_factory.mktemp("compute")))


def report(folder, **reach):
    return write_report(
        folder,
        window=100,
        points=50,
        resamples=300,
        reach={"reference": "ref", "step": STEPS, "window": 100, **reach},
    )


def test_core_seconds_to_reach_by_hand(out):
    steps = pd.read_csv(out / "reach.csv").set_index("composition")
    assert steps.loc["N7", ["steps_min", "steps_max"]].tolist() == [1000.0, 1500.0]
    table = pd.read_csv(out / "reach_core_seconds.csv").set_index("composition")
    assert list(table.index) == ["N7", "ref"]  # old and half have no record for every run
    n7 = table.loc["N7"]
    # seed 0 at step 1,000: its first window, 2.0; seed 1 at 1,200: 3.0 + 1.0 x 200/1,000;
    # seed 2 at 1,500: 1.0 + 2.0 x 500/1,000
    assert n7[["seeds", "reached"]].tolist() == [3, 3]
    assert n7["core_s_mean"] == pytest.approx((2.0 + 3.2 + 2.0) / 3)
    assert n7[["core_s_min", "core_s_max"]].tolist() == pytest.approx([2.0, 3.2])
    assert 2.0 - 1e-9 <= n7["ci_low"] < n7["ci_high"] <= 3.2 + 1e-9
    assert n7["budget_core_s"] == pytest.approx((6.0 + 4.0 + 3.0) / 3)
    # ref reaches its own rate at step 100: 0.5 x 100/1,000
    assert table.loc["ref", ["core_s_mean", "ci_low", "ci_high"]].tolist() == pytest.approx(
        [0.05] * 3
    )
    md = (out / "report.md").read_text()
    core = md.index("## Core-seconds to reach ref's rate at step 2,000")
    assert md.index("## Steps to reach ref's rate at step 2,000") < core  # right after it
    assert "Left out of this table: half (1 of 2 runs with no compute record)" in md[core:]
    assert "Core-seconds to reach ref&#x27;s" not in (out / "report.html").read_text()


def test_summary_gives_the_agents_and_the_envs_core_seconds(out):
    table = pd.read_csv(out / "summary.csv").set_index("composition")
    before = ["seeds", "total_reward", "ci_low", "ci_high", "reward_per_1000_last_10pct"]
    assert list(table.columns[: len(before)]) == before and table.columns[-3] == "wall_seconds"
    # per 1,000 steps over 2,000 steps: N7's seeds 6/2, 4/2 and 3/2
    assert table.loc["N7", "agent_core_s_per_1000"] == pytest.approx(13 / 6)
    assert table.loc["N7", "env_core_s_per_1000"] == pytest.approx(0.3)
    assert table.loc["ref", ["agent_core_s_per_1000", "env_core_s_per_1000"]].tolist() == (
        pytest.approx([0.5, 0.1])
    )
    assert table.loc[["old", "half"], "agent_core_s_per_1000"].isna().all()
    assert "Agent (env) core-seconds per 1,000 steps" in (out / "report.md").read_text()


def test_core_seconds_are_shown_to_three_significant_digits():
    # a tabular agent's ~0.008 s per 1,000 steps would show as 0.0 at two decimals
    assert [short(v) for v in (0.008216, 2.16667, 41.26, 1234.6, np.nan)] == [
        "0.00822",
        "2.17",
        "41.3",
        "1,235",
        "nan",
    ]


def test_compute_figures_leave_out_and_name_runs_without_a_record(out):
    md = (out / "report.md").read_text()
    figures = md[md.index("## Figures") :]
    for name in ("cumulative_reward", "per_step_reward"):
        for suffix in (".png", "_vs_compute.png", "_vs_compute.svg"):
            assert (out / f"{name}{suffix}").stat().st_size > 0
        # each compute figure right after its steps figure
        assert f"![{name}.png]({name}.png)\n![{name}_vs_compute.png]" in figures
    assert (
        "Left out of the figures against compute: half (1 of 2 runs with no compute record); "
        "old (2 of 2 runs with no compute record)." in figures
    )
    html = (out / "report.html").read_text()
    assert html.count("data:image/png;base64,") == 4


def test_the_compute_figure_draws_only_compositions_with_records(folder):
    from shepherd.report import load
    from shepherd.report.compute import usable
    from shepherd.report.compute_figures import plot_compute
    from shepherd.report.tables import groups_of

    loaded = load(folder, 100, 50)
    groups = groups_of(loaded.runs)
    found = usable(groups)
    drawn = plot_compute(
        groups,
        found,
        loaded.points,
        np.random.default_rng(0),
        100,
        [(lambda r: r.cumulative, "", None)],
        "points",
        "Cumulative reward",
        folder / "figure.png",
    )
    assert drawn == ["N7", "ref"] and (folder / "figure.svg").exists()


# measured 2.5 s (its own report); the module's shared report covers the figures quick
@pytest.mark.slow
def test_runs_shorter_than_the_window_get_an_empty_compute_figure(folder):
    # every per-step reward point is NaN before the first full window: nothing to log-scale
    out = write_report(folder, window=5000, points=20, resamples=50)
    assert (out / "per_step_reward_vs_compute.png").stat().st_size > 0


def test_provenance_names_the_machines_that_measured(out):
    md = (out / "report.md").read_text()
    line = next(x for x in md.splitlines() if x.startswith("- Compute measured on: "))
    assert "Test CPU 3000, 8 logical cores (N7)" in line
    assert "Other CPU, 4 logical cores, 2 torch threads (ref)" in line
    assert "they vary by machine" in line


def test_a_folder_without_compute_records_reports_as_before(folder):
    for agent in ("N7", "ref", "half"):
        for seed in range(2):
            path = run_dir(folder, agent, seed) / "_run.json"
            meta = json.loads(path.read_text())
            meta.pop("compute", None)
            path.write_text(json.dumps(meta))
    out = report(folder)
    table = pd.read_csv(out / "summary.csv")
    assert table.columns[-1] == "wall_seconds"
    assert not list(out.glob("*compute*")) and not list(out.glob("*core_seconds*"))
    md = (out / "report.md").read_text()
    assert "core-seconds" not in md.lower() and "Compute measured" not in md


def test_a_record_that_does_not_fit_its_run_is_refused():
    fits = {"compute": record([1.0, 2.0], [0.1, 0.1])}
    compute, why = of_run(fits, 1500)  # a short last window
    assert why == "" and compute.ends.tolist() == [0, 1000, 1500]
    assert compute.agent_at([500, 1250, np.nan]) == pytest.approx([0.5, 2.0, np.nan], nan_ok=True)
    assert of_run(fits, 2500) == (None, "a compute record that does not fit its 2,500 steps")
    assert of_run({}, 2000) == (None, "no compute record")
    assert of_run({"compute": {"window": 1000}}, 2000) == (None, "a damaged compute record")
    negative = {"compute": record([1.0, -2.0], [0.1, 0.1])}
    assert of_run(negative, 2000) == (None, "a damaged compute record")


def test_curves_are_read_at_a_shared_grid_of_core_seconds():
    curves = np.array([[0.0, 1.0, 2.0], [0.0, 10.0, 20.0]])
    at = [np.array([1.0, 2.0, 4.0]), np.array([2.0, 2.0, 8.0])]  # seed 1: a window of 0 s
    grid, read = on_grid(curves, at, 3)
    # from the larger first (2) to the smaller last (4), log-spaced
    assert grid == pytest.approx([2.0, 2.0**1.5, 4.0])
    assert read[0] == pytest.approx([1.0, 1.0 + (2.0**1.5 - 2.0) / 2.0, 2.0])
    # seed 1 at 2 s is its later point (10); then linear towards 20 at 8 s
    assert read[1] == pytest.approx([10.0, 10.0 + 10.0 * (2.0**1.5 - 2.0) / 6.0, 10.0 + 20 / 6])
    assert on_grid(curves, [np.array([1.0, 2.0, 3.0]), np.array([5.0, 6.0, 7.0])], 3) is None


@pytest.fixture
def goal_folder(tmp_path):
    """test_goal_report's N5 runs, with compute records: seed s spends s + 1 core-seconds
    per 1,000 steps."""
    write_json(tmp_path / "experiment.json", {"config": {"steps": T, "env": env()}})
    for seed, columns in enumerate(N5):
        write_goal_run(tmp_path, "N5", seed, columns)
        path = run_dir(tmp_path, "N5", seed) / "_run.json"
        meta = json.loads(path.read_text())
        meta["compute"] = record([seed + 1.0, seed + 1.0], [0.5, 0.5])
        path.write_text(json.dumps(meta))
    return tmp_path


@pytest.mark.slow
def test_core_seconds_to_reach_a_goal_bar_by_hand(goal_folder):
    out = write_report(
        goal_folder,
        window=400,
        points=50,
        resamples=300,
        reach={"success": 0.5, "goals": 2.5, "window": 400},
    )
    # 50% success at steps 1,200 (seed 0), 800 (seed 1), never (seed 2): test_goal_report
    success = pd.read_csv(out / "reach_success_core_seconds.csv").set_index("composition")
    n5 = success.loc["N5"]
    assert n5[["seeds", "reached", "never"]].tolist() == [3, 2, 1]
    assert n5[["core_s_mean", "core_s_median", "core_s_min", "core_s_max"]].tolist() == (
        pytest.approx([1.4, 1.4, 1.2, 1.6])
    )
    assert n5["budget_core_s"] == pytest.approx((2 + 4 + 6) / 3)
    # 2.5 goals per 1,000 steps at steps 1,190, 790 and 400
    goals = pd.read_csv(out / "reach_goals_core_seconds.csv").set_index("composition").loc["N5"]
    assert goals[["core_s_min", "core_s_median", "core_s_max"]].tolist() == pytest.approx(
        [1.19, 1.2, 1.58]
    )
    md = (out / "report.md").read_text()
    assert "## Core-seconds to reach 50% success" in md
    assert "## Core-seconds to reach 2.5 goals per 1,000 steps" in md
    for name in ("success_rate", "goals_per_1000", "per_step_reward"):
        assert (out / f"{name}_vs_compute.png").stat().st_size > 0
    summary = pd.read_csv(out / "summary.csv").set_index("composition")
    assert summary.loc["N5", "agent_core_s_per_1000"] == pytest.approx(2.0)
    assert summary.loc["N5", "env_core_s_per_1000"] == pytest.approx(0.5)


@pytest.mark.slow
def test_a_sweeps_records_reach_the_report(tmp_path):
    """Through run_sweep: real records (a short last window of 200 steps), one machine."""
    from helpers import config, quiet

    from shepherd.harness.sweep import run_sweep

    cfg = config(
        "steps=1200",
        "seeds=2",
        "workers=1",
        "report=false",
        "experiment.compositions=[{kind: random}, {kind: greedy}]",
    )
    run_sweep(cfg, tmp_path / "out", echo=quiet)
    out = write_report(tmp_path / "out", window=200, points=30, resamples=100)
    table = pd.read_csv(out / "summary.csv").set_index("composition")
    assert (table[["agent_core_s_per_1000", "env_core_s_per_1000"]] > 0).all().all()
    assert (out / "per_step_reward_vs_compute.png").stat().st_size > 0
    md = (out / "report.md").read_text()
    assert "- Compute measured on: " in md and "Left out of the figures" not in md


def test_no_composition_with_a_record_for_every_run_is_said_so():
    from types import SimpleNamespace

    from shepherd.report.compute import figure_note, usable

    def run(meta):
        return SimpleNamespace(meta=meta, steps=STEPS, config={"agent": {"kind": "random"}})

    with_record = {"compute": record([1.0, 1.0], [0.1, 0.1])}
    groups = {"half": [run(with_record), run({})]}
    assert figure_note(groups, usable(groups), False, False) == (
        " No figures against compute: no composition has a compute record for every run "
        "(half: 1 of 2 runs with no compute record)."
    )
    old = {"old": [run({}), run({})]}  # written before compute was recorded: no word of it
    assert figure_note(old, usable(old), False, False) == ""
