"""Goal-task reports: success and touched rates per episode, goals per 1,000 steps, the
summary table and steps to reach a bar, against hand-computed values of hand-made runs."""

import numpy as np
import pandas as pd
import pytest
from helpers import in_process, shepherd_run

from shepherd.harness.store import StoreError, steps_table, write_json, write_run
from shepherd.report import load, write_report
from shepherd.report.goals import episode_marks, share_curve, trailing_sums
from shepherd.report.reach_goals import first_goals, first_success

T, EPISODE = 2000, 200  # ten 200-step episodes, ending at steps 199, 399, ..., 1999


def env(protocol="episodic", episode_steps=EPISODE):
    return {
        "name": "pointmass",
        "maze": "UMaze",
        "maze_map": None,
        "reward_type": "sparse",
        "continuing_task": True,
        "reset_target": protocol == "lifelong",
        "protocol": protocol,
        "episode_steps": episode_steps if protocol == "episodic" else None,
        "force": 1.0,
    }


def episodes(outcomes, touched_only=(), t=T, length=EPISODE):
    """(reward, green, red, reset, success) of a run of `length`-step episodes: episode i
    ends at the goal if outcomes[i] (the point enters 10 steps before its end and stays);
    an episode in `touched_only` passes through the goal (steps 50-41 before its end) and
    ends away from it."""
    reset, success, green = np.zeros(t, bool), np.zeros(t, bool), np.zeros(t, np.int8)
    reset[length - 1 :: length] = True
    for i, won in enumerate(outcomes):
        end = (i + 1) * length - 1
        if won:
            success[end - 10 : end + 1], green[end - 10] = True, 1
        if i in touched_only:
            success[end - 50 : end - 40], green[end - 50] = True, 1
    return success.astype(np.float32), green, np.zeros(t), reset, success


def write(folder, agent, seed, columns, protocol="episodic", kind="shepherd", **env_keys):
    config = {
        "agent": {"kind": kind, "resolutions": [5] if kind == "shepherd" else []},
        "env": env(protocol, **env_keys),
        "steps": len(columns[0]),
    }
    write_run(
        folder,
        agent,
        seed,
        steps_table(*columns[:4], success=columns[4]),
        {"config": config, "hash": "x", "wall_seconds": 2.0},
    )


#: N5's three seeds: success rates 5/10, 5/10, 0/10; touched 5/10, 6/10, 1/10
N5 = [
    episodes([0, 0, 0, 0, 0, 1, 1, 1, 1, 1]),
    episodes([0, 0, 0, 1, 0, 1, 0, 1, 1, 1], touched_only=[4]),
    episodes([0] * 10, touched_only=[0]),
]


def no_resets(columns):
    reward, green, red, _, success = columns
    return reward, green, red, np.zeros(len(reward), bool), success


@pytest.fixture
def folder(tmp_path):
    write_json(tmp_path / "experiment.json", {"config": {"steps": T}})
    for seed, columns in enumerate(N5):
        write(tmp_path, "N5", seed, columns)
    for seed in range(2):
        write(tmp_path, "random", seed, episodes([0] * 10), kind="random")
        write(tmp_path, "long", seed, no_resets(episodes([])), episode_steps=3000)
    return tmp_path


def test_episode_marks_by_hand():
    reset = np.array([0, 0, 1, 0, 0, 1, 0], bool)  # episodes 0-2 and 3-5; 6 unfinished
    success = np.array([0, 1, 0, 0, 1, 1, 1], bool)
    ended, won, touched = episode_marks(reset, success)
    assert ended.tolist() == [0, 0, 1, 0, 0, 1, 0]
    assert won.tolist() == [0, 0, 0, 0, 0, 1, 0]  # only the second ends at the goal
    assert touched.tolist() == [0, 0, 1, 0, 0, 1, 0]  # the first passed through it
    # a lifelong run has no episodes
    assert [m.sum() for m in episode_marks(np.zeros(5, bool), np.ones(5, bool))] == [0, 0, 0]


def test_trailing_shares_by_hand():
    values = np.arange(6.0)  # 0 1 2 3 4 5
    assert trailing_sums(values, 2, np.array([0, 1, 5])).tolist() == [0.0, 1.0, 9.0]
    ended = np.array([0, 1, 0, 1, 0, 1], float)
    won = np.array([0, 0, 0, 1, 0, 1], float)
    share = share_curve(won, ended, 3, np.array([1, 2, 3, 4, 5]))
    # index 1: before the first full window; 2: ends {1} -> 0; 3: {1, 3} -> 1/2;
    # 4: {3} -> 1; 5: {3, 5} -> 1
    assert np.isnan(share[0]) and share[1:].tolist() == [0.0, 0.5, 1.0, 1.0]
    assert np.isnan(share_curve(won, np.zeros(6), 3, np.array([4]))[0])  # no episode


def test_per_run_scores_by_hand(folder):
    runs = {(r.agent, r.seed): r.goal for r in load(folder, 400, 50).runs}
    first, second, third = (runs["N5", s] for s in range(3))
    assert [g.episodes for g in (first, second, third)] == [10, 10, 10]
    assert [g.success_rate for g in (first, second, third)] == [0.5, 0.5, 0.0]
    assert [g.touched_rate for g in (first, second, third)] == pytest.approx([0.5, 0.6, 0.1])
    # the last 200 steps hold episode 9's end: won by seeds 0 and 1
    assert [g.final_success for g in (first, second, third)] == [1.0, 1.0, 0.0]
    # 5, 6 and 1 goals in 2,000 steps; the last 200 steps hold one of seeds 0 and 1's
    assert [g.goals_per_1000 for g in (first, second, third)] == [2.5, 3.0, 0.5]
    assert [g.late_goals for g in (first, second, third)] == [5.0, 5.0, 0.0]
    assert first.reward_per_step == pytest.approx(5 * 11 / 2000)
    long = runs["long", 0]
    assert long.episodes == 0 and np.isnan(long.success_rate) and np.isnan(long.final_success)
    assert np.isnan(long.success).all()


def test_success_curve_by_hand(folder):
    loaded = load(folder, 400, 2000)  # every step a point
    first = next(r.goal for r in loaded.runs if (r.agent, r.seed) == ("N5", 0))
    # every full 400-step window holds two episode ends; at step 1,200 (index 1199) they
    # are episodes 4 (lost) and 5 (won), at step 1,400 episodes 5 and 6 (both won)
    assert np.isnan(first.success[398]) and first.success[399] == 0.0
    assert first.success[1199] == 0.5 and first.success[1399] == 1.0
    # seed 0's first goal (step 1,190) is in the trailing window until step 1,589
    assert first.goals[1189] == pytest.approx(1000 / 400)


@pytest.mark.slow
def test_summary_table_by_hand(folder):
    out = write_report(folder, window=400, points=50, resamples=300)
    table = pd.read_csv(out / "summary.csv").set_index("composition")
    n5 = table.loc["N5"]
    assert n5["seeds"] == 3 and n5["episodes"] == 10
    assert n5["final_success"] == pytest.approx(2 / 3)
    assert 0.0 <= n5["final_success_ci_low"] < n5["final_success_ci_high"] <= 1.0
    assert n5["success_rate"] == pytest.approx(1 / 3)
    assert n5["touched_rate"] == pytest.approx(0.4)
    assert n5["goals_per_1000"] == pytest.approx(2.0)
    assert 0.5 <= n5["goals_ci_low"] < 2.0 < n5["goals_ci_high"] <= 3.0
    assert n5["goals_per_1000_last_10pct"] == pytest.approx(10 / 3)
    # reward 1 while at the goal: 11 steps per won episode, 10 per pass through it
    assert n5["reward_per_step"] == pytest.approx((55 + 65 + 10) / 3 / 2000)
    assert table.loc["random", ["final_success", "success_rate", "goals_per_1000"]].tolist() == [
        0.0,
        0.0,
        0.0,
    ]
    # a composition without a completed episode reports NaN, not a crash
    assert table.loc["long", "episodes"] == 0 and np.isnan(table.loc["long", "final_success"])
    assert table.loc["long", "goals_per_1000"] == 0.0
    md = (out / "report.md").read_text()
    assert "episodic protocol" in md and "Success rate: the share of completed episodes" in md
    assert "- long: no completed episode yet (runs of 2,000 steps)" in md
    for name in ("success_rate.png", "goals_per_1000.png", "per_step_reward.png"):
        assert (out / name).stat().st_size > 0 and f"]({name})" in md
    assert "cumulative_reward.png" not in md
    page = (out / "report.html").read_text()
    assert "no completed episode yet" in page and "data:image/png;base64," in page


def test_first_success_by_hand():
    reset = np.array([0, 1, 0, 1, 0, 0], bool)  # episodes end at indices 1 (lost) and 3 (won)
    success = np.array([0, 0, 0, 1, 0, 0], bool)
    # window 3: index 3's window holds both ends (1/2); index 4's only the won one
    assert first_success(reset, success, 0.5, 3) == 4.0
    assert first_success(reset, success, 1.0, 3) == 5.0  # once the lost episode drops out
    assert np.isnan(first_success(reset, success, 1.0, 6))  # both ends in the only window
    assert np.isnan(first_success(reset, success, 0.5, 7))  # shorter than the window
    assert np.isnan(first_success(np.zeros(6, bool), np.ones(6, bool), 0.5, 3))  # no episodes
    # goals: 2 in steps 3-4 (1-based) reach 1,000 per 1,000 steps in a 2-step window
    assert first_goals(np.array([0, 0, 1, 1, 0], np.int8), 1000.0, 2) == 4.0
    assert np.isnan(first_goals(np.zeros(5, np.int8), 1.0, 2))


@pytest.mark.slow
def test_steps_to_reach_success_and_goals_by_hand(folder):
    out = write_report(
        folder,
        window=400,
        points=50,
        resamples=300,
        reach={"success": 0.5, "goals": 2.5, "window": 400},
    )
    table = pd.read_csv(out / "reach_success.csv").set_index("composition")
    # windows of 400 steps hold two episode ends: seed 0 first has one of two won at step
    # 1,200 (episodes 4 and 5), seed 1 at step 800 (episodes 2 and 3), seed 2 never
    n5 = table.loc["N5"]
    assert n5[["seeds", "reached", "never"]].tolist() == [3, 2, 1]
    assert n5[["steps_mean", "steps_median", "steps_min", "steps_max"]].tolist() == [
        1000.0,
        1000.0,
        800.0,
        1200.0,
    ]
    assert 800.0 <= n5["ci_low"] < n5["ci_high"] <= 1200.0 and n5["budget"] == T
    assert table.loc["random", ["reached", "never"]].tolist() == [0, 2]
    assert table.loc["long", ["reached", "never"]].tolist() == [0, 2]
    # 2.5 goals per 1,000 steps in 400 steps: one goal. Firsts at steps 1,190 and 790;
    # seed 2's (step 150) counts from the first full window, step 400
    goals = pd.read_csv(out / "reach_goals.csv").set_index("composition").loc["N5"]
    assert goals[["reached", "steps_min", "steps_median", "steps_max"]].tolist() == [
        3,
        400.0,
        790.0,
        1190.0,
    ]
    assert goals["steps_mean"] == pytest.approx((1190 + 790 + 400) / 3)
    md = (out / "report.md").read_text()
    assert "## Steps to reach 50% success" in md and "## Steps to reach 2.5 goals per 1,000" in md
    assert "`never` counts the seeds" in md
    # a bar of 1: two won episodes in a row; seeds 0 (episodes 5, 6) and 1 (7, 8)
    out = write_report(
        folder, window=400, points=50, resamples=100, reach={"success": 1, "window": 400}
    )
    n5 = pd.read_csv(out / "reach_success.csv").set_index("composition").loc["N5"]
    assert n5[["steps_min", "steps_max"]].tolist() == [1400.0, 1800.0]
    assert not (out / "reach_goals.csv").exists()


@pytest.fixture
def lifelong(tmp_path):
    write_json(tmp_path / "experiment.json", {"config": {"steps": T}})
    for seed, at in enumerate([[99, 499, 1099, 1899], [1949]]):
        green = np.zeros(T, np.int8)
        green[at] = 1
        columns = (green.astype(np.float32), green, np.zeros(T), np.zeros(T, bool), green > 0)
        write(tmp_path, "N5", seed, columns, protocol="lifelong")
    return tmp_path


@pytest.mark.slow
def test_lifelong_reports_goals_per_1000_only(lifelong):
    out = write_report(
        lifelong, window=500, points=50, resamples=200, reach={"goals": 4.0, "window": 500}
    )
    table = pd.read_csv(out / "summary.csv").set_index("composition")
    assert "final_success" not in table.columns and "episodes" not in table.columns
    # 4 and 1 goals in 2,000 steps; the last 200 steps hold 1 of each
    assert table.loc["N5", "goals_per_1000"] == pytest.approx((2.0 + 0.5) / 2)
    assert table.loc["N5", "goals_per_1000_last_10pct"] == pytest.approx(5.0)
    assert (out / "goals_per_1000.png").exists() and not (out / "success_rate.png").exists()
    assert "lifelong protocol" in (out / "report.md").read_text()
    # 4 per 1,000 in 500 steps: 2 goals, first held at step 500 (goals at steps 100 and
    # 500); seed 1's one goal never is
    reach = pd.read_csv(out / "reach_goals.csv").set_index("composition").loc["N5"]
    assert reach[["reached", "never", "steps_min"]].tolist() == [1, 1, 500.0]


def test_bad_or_misplaced_bars_are_named(folder, tmp_path, monkeypatch):
    import shepherd.report.write as write

    def drawn(*args):
        raise AssertionError("the report was built before its bars were checked")

    monkeypatch.setattr(write, "_write_files", drawn)  # each refusal comes first
    with pytest.raises(StoreError, match=r"experiment.reach.success must be in \(0, 1\], got 1.5"):
        write_report(folder, resamples=50, reach={"success": 1.5})
    with pytest.raises(StoreError, match="experiment.reach.goals must be a number > 0"):
        write_report(folder, resamples=50, reach={"goals": 0})
    water = tmp_path / "water"
    write_json(water / "experiment.json", {"config": {"steps": 100}})
    write_run(
        water,
        "N5",
        0,
        steps_table(*np.zeros((3, 100)), np.zeros(100, bool)),
        {"config": {"agent": {"kind": "shepherd"}, "steps": 100}, "hash": "x", "wall_seconds": 1},
    )
    with pytest.raises(StoreError, match="scores a goal task"):
        write_report(water, resamples=50, reach={"success": 0.5})


def test_cli_refuses_a_bar_out_of_range(folder):
    result = in_process("report", folder, "--reach-success", "0")
    assert result.returncode == 2 and "--reach-success must be in (0, 1], got 0.0" in result.stderr


@pytest.mark.parametrize(
    "override,match",
    [
        ("experiment.reach.success=1.5", r"experiment.reach.success must be in \(0, 1\]"),
        ("experiment.reach.success=0", r"experiment.reach.success must be in \(0, 1\]"),
        ("experiment.reach.goals=-2", "experiment.reach.goals must be a number > 0"),
    ],
)
def test_bad_bars_are_refused_by_the_config_checks(override, match):
    from helpers import config

    from shepherd.harness.schema import ConfigError

    with pytest.raises(ConfigError, match=match):
        config("env=pointmass", "experiment=single", override)
    assert config("env=pointmass", "experiment=single", "experiment.reach.success=0.9")[
        "experiment"
    ]["reach"]["success"] == pytest.approx(0.9)
    with pytest.raises(ConfigError, match="experiment.reach.success scores a goal task"):
        config("experiment.reach.success=0.9")  # WaterWorld


@pytest.mark.slow
def test_shepherd_run_pointmass_writes_a_goal_report(tmp_path):
    result = shepherd_run(
        "env=pointmass",
        "experiment.compositions=[{kind: shepherd, resolutions: [5], velocity_bins: 3},"
        "{kind: random}]",
        "steps=2000",
        "seeds=2",
        "experiment.reach.success=0.5",
        "experiment.reach.window=1000",
        f"out={tmp_path / 'out'}",
        cwd=tmp_path,
    )
    assert result.returncode == 0, result.stderr
    report = tmp_path / "out" / "report"
    md = (report / "report.md").read_text()
    assert "final_success" in md and "goals_per_1000" in md and "Touched rate" in md
    assert "## Steps to reach 50% success" in md
    table = pd.read_csv(report / "summary.csv")
    assert set(table["composition"]) == {"N5", "random"}
    # UMaze episodes of 300 steps: 6 complete in 2,000
    assert table["episodes"].tolist() == [6.0, 6.0]
    for name in ("success_rate.png", "goals_per_1000.png", "per_step_reward.png"):
        assert (report / name).stat().st_size > 0
    assert (report / "reach_success.csv").exists()
