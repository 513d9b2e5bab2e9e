"""Recovery after events and the events' markers: hand-made runs whose rewards dip and come
back at known steps, against hand-computed recoveries and losses."""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from helpers import in_process

from shepherd.harness.store import StoreError, steps_table, write_json, write_run
from shepherd.lifelong.events import Event, Swap
from shepherd.report import write_report
from shepherd.report.figures import draw_events, event_marks_of
from shepherd.report.lifelong import options, recover, run_recoveries

T, EVENT = 10000, 5000
SWAP = {"name": "waterworld", "events": [{"step": EVENT, "swap": True}]}
EXACT = {"share": 1.0}  # 100% of the pre-event rate: the dip's end exactly


def dip(gap: int, t: int = T, step: int = EVENT, every: int = 10) -> np.ndarray:
    """(t,) rewards: +1 every `every` steps (0.1 per step; at steps 9, 19, ...), none over
    [step, step + gap), then again in the same phase."""
    reward = np.zeros(t, np.float32)
    reward[every - 1 :: every] = 1.0
    reward[step : step + gap] = 0.0
    return reward


def write(folder, agent, seed, reward, env=SWAP, agent_events=None, kind="shepherd"):
    spec = {"kind": kind, "resolutions": [5]} | ({"events": agent_events} if agent_events else {})
    config = {"agent": spec, "env": env, "steps": len(reward)}
    n = len(reward)
    write_run(
        folder,
        agent,
        seed,
        steps_table(reward, np.zeros(n), np.zeros(n), np.zeros(n, bool)),
        {"config": config, "hash": "x", "wall_seconds": 1.0},
    )


@pytest.fixture
def folder(tmp_path):
    write_json(tmp_path / "experiment.json", {"config": {"steps": T}})
    for seed in range(3):
        write(tmp_path, "N5", seed, dip(1500))
    # seed 0 recovers after 1,000 steps; seed 1 never does (no reward after the event)
    write(tmp_path, "N3", 0, dip(1000))
    write(tmp_path, "N3", 1, dip(T))
    return tmp_path


def test_recovery_is_the_end_of_the_dip_on_the_stride_grid():
    opts = options(EXACT)
    found = recover(dip(1500).astype(float), EVENT, 0, T, opts)
    assert (found.status, found.steps) == ("recovered", 1500.0)
    assert found.pre == pytest.approx(0.1) and found.after == pytest.approx(0.025)
    assert found.lost == pytest.approx(150.0)  # 1,500 steps x 0.1 points missed
    # a dip ending off the grid recovers at the next grid step: 1,550 -> 1,600, and the
    # 50 steps of 0.1 scored again there are not counted as lost
    off = recover(dip(1550).astype(float), EVENT, 0, T, opts)
    assert (off.steps, off.lost) == (1600.0, pytest.approx(155.0))


def test_the_default_share_allows_a_tenth_of_the_window_still_in_the_dip():
    # 90% of 0.1 over 2,000 steps is 180 points: 200 dip steps may still be in the window
    found = recover(dip(1500).astype(float), EVENT, 0, T, options(None))
    assert found.steps == 1300.0 and found.lost == pytest.approx(130.0)


def test_never_and_no_bar():
    never = recover(dip(T).astype(float), EVENT, 0, T, options(None))
    assert never.status == "never" and np.isnan(never.steps)
    assert never.lost == pytest.approx(0.1 * (T - EVENT))  # to the run's end
    zero = recover(np.zeros(T), EVENT, 0, T, options(None))
    assert zero.status == "n/a" and np.isnan(zero.steps) and np.isnan(zero.lost)


def test_windows_are_clipped_to_the_neighbouring_events():
    # a second event at 7,000: the first's windows must end by it, so only k = 0 fits,
    # scoring 50 points in [5,000, 7,000) (it would recover at 1,300 without the second);
    # the second's pre-event rate is over [5,000, 7,000), not its 3,000 steps before
    events = [Event(s, "task", Swap(), f'{{"step":{s},"swap":true}}') for s in (5000, 7000)]
    first, second = run_recoveries(dip(1500).astype(float), events, options({"before": 3000}))
    assert first.status == "never" and first.lost == pytest.approx(2000 * 0.1 - 50)
    assert second.pre == pytest.approx(50 / 2000)  # not (100 + 50) / 3000
    assert (second.status, second.steps, second.lost) == ("recovered", 0.0, 0.0)


def test_bad_options_are_named():
    with pytest.raises(StoreError, match="recovery.window must be a positive integer"):
        options({"window": 0})
    with pytest.raises(StoreError, match=r"recovery.share must be in \(0, 1\]"):
        options({"share": 1.5})
    with pytest.raises(StoreError, match="recovery.before must be a positive integer"):
        write_report(Path("/nonexistent"), recovery={"before": -1})  # before reading runs


@pytest.mark.slow
def test_report_tables_recovery_by_composition(folder):
    out = write_report(folder, window=500, points=50, resamples=200, recovery=EXACT)
    table = pd.read_csv(out / "recovery.csv").set_index("composition")
    n5, n3 = table.loc["N5"], table.loc["N3"]
    assert (n5.event, n5.step, n5.seeds) == ("swap@5000", EVENT, 3)
    assert (n5.recovered, n5.never, n5.no_bar) == (3, 0, 0)
    assert n5.steps_mean == 1500.0 == n5.ci_low == n5.ci_high == n5.steps_median
    assert n5.lost_mean == pytest.approx(150.0)
    assert n5.pre_per_1000 == pytest.approx(100.0) and n5.after_per_1000 == pytest.approx(25.0)
    assert (n3.recovered, n3.never, n3.steps_mean) == (1, 1, 1000.0)
    assert n3.lost_mean == pytest.approx((100.0 + 500.0) / 2)  # the never seed: to the end
    md = (out / "report.md").read_text()
    assert "## Recovery after events" in md and "at least 100% of the pre-event rate" in md
    assert "Recovery after events" in (out / "report.html").read_text()
    assert "![rate_around_events.png](rate_around_events.png)" in md
    assert (out / "rate_around_events.png").stat().st_size > 0


@pytest.mark.slow
def test_no_events_no_section(tmp_path):
    write_json(tmp_path / "experiment.json", {"config": {"steps": T}})
    write(tmp_path, "N5", 0, dip(0), env={"name": "waterworld"})
    out = write_report(tmp_path, window=500, points=50, resamples=50)
    assert not (out / "recovery.csv").exists() and not (out / "rate_around_events.png").exists()
    md = (out / "report.md").read_text()
    assert "Recovery" not in md and "vertical lines" not in md


@pytest.mark.slow
def test_a_zero_pre_event_rate_is_na_and_said_so(tmp_path):
    write_json(tmp_path / "experiment.json", {"config": {"steps": T}})
    write(tmp_path, "idle", 0, np.zeros(T, np.float32))
    out = write_report(tmp_path, window=500, points=50, resamples=50)
    row = pd.read_csv(out / "recovery.csv").iloc[0]
    assert (row.no_bar, row.recovered, row.never) == (1, 0, 0) and np.isnan(row.steps_mean)
    assert "- idle, swap@5000: recovery n/a" in (out / "report.md").read_text()


def test_marks_task_events_once_and_agent_events_in_their_colour():
    class R:
        def __init__(self, agent, config):
            self.agent, self.config = agent, config

    add = {"kind": "multi", "resolutions": [5], "events": [{"step": 2500, "add": 23}]}
    groups = {
        "N5": [R("N5", {"env": SWAP, "agent": {"kind": "shepherd"}})] * 2,
        "M": [R("M", {"env": SWAP, "agent": add})],
    }
    marks = event_marks_of(groups, {"N5": "red", "M": "blue"})
    assert marks == [(2500, "add N23@2500", "blue"), (EVENT, "swap@5000", "0.35")]
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots()
    lines = draw_events(ax, marks)
    assert [line.get_xdata()[0] for line in lines] == [2500, EVENT]
    assert [t.get_text().strip() for t in ax.texts] == ["add N23@2500", "swap@5000"]
    plt.close(fig)


@pytest.mark.slow
def test_every_curve_figure_draws_the_markers(folder, monkeypatch):
    from shepherd.report import figures, lifelong

    drawn = []
    real = figures.draw_events
    monkeypatch.setattr(figures, "draw_events", lambda ax, m: drawn.append(m) or real(ax, m))
    write_report(folder, window=500, points=50, resamples=50)
    # cumulative, per-step reward and the figure around the event
    assert drawn == [[(EVENT, "swap@5000", "0.35")]] * 3  # the third: around the event
    assert (folder / "report" / lifelong.FIGURE).exists()


@pytest.mark.slow
def test_cli_recovery_options(folder):
    args = [folder, "--resamples", "50"]
    args += ["--window", "500", "--recovery-share", "1.0", "--recovery-stride", "500"]
    result = in_process("report", *args)
    assert result.returncode == 0, result.stderr
    table = pd.read_csv(folder / "report" / "recovery.csv").set_index("composition")
    assert table.loc["N5", "steps_mean"] == 1500.0
    bad = in_process("report", *args[:-1], "0")
    assert bad.returncode == 2 and "--recovery-stride must be a positive integer" in bad.stderr
    bad = in_process("report", *args[:-3], "1.5")
    assert bad.returncode == 2 and "--recovery-share must be in (0, 1]" in bad.stderr


@pytest.mark.slow
def test_goal_tasks_score_goals_reached_and_mark_their_curves(tmp_path, monkeypatch):
    from shepherd.env.goal.mazes import MAZES
    from shepherd.report import figures

    env = {
        "name": "pointmass",
        "maze": "UMaze",
        "maze_map": None,
        "reward_type": "sparse",
        "continuing_task": True,
        "reset_target": True,
        "protocol": "lifelong",
        "episode_steps": None,
        "force": 1.0,
        "events": [{"step": EVENT, "maze_map": MAZES["UMaze"]}],
    }
    green = dip(1500).astype(np.int8)  # a goal every 10 steps, none in the dip
    n = len(green)
    config = {"agent": {"kind": "shepherd", "resolutions": [5]}, "env": env, "steps": n}
    write_json(tmp_path / "experiment.json", {"config": {"steps": n}})
    write_run(
        tmp_path,
        "N5",
        0,
        # no reward at all: the score must be the goals reached, not the reward
        steps_table(np.zeros(n), green, np.zeros(n), np.zeros(n, bool), success=green > 0),
        {"config": config, "hash": "x", "wall_seconds": 1.0},
    )
    drawn = []
    real = figures.draw_events
    monkeypatch.setattr(figures, "draw_events", lambda ax, m: drawn.append(m) or real(ax, m))
    out = write_report(tmp_path, window=500, points=50, resamples=50, recovery=EXACT)
    row = pd.read_csv(out / "recovery.csv").iloc[0]
    assert (row.event, row.steps_mean, row.lost_mean) == (
        "maze_map@5000",
        1500.0,
        pytest.approx(150),
    )
    assert "mean goals reached per step" in (out / "report.md").read_text()
    # goals per 1,000 and per-step reward (no episodes: no success figure), no figure around
    assert drawn == [[(EVENT, "maze_map@5000", "0.35")]] * 2
    assert not (out / "rate_around_events.png").exists()
