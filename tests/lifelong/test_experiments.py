"""The life-long experiments run from their committed configs, at a small size."""

import importlib.util

import pandas as pd
import pytest
from helpers import config, quiet

from shepherd.harness.envs import rules_of
from shepherd.harness.sweep import run_sweep
from shepherd.report.write import write_report

HAS_SB3 = importlib.util.find_spec("stable_baselines3") is not None


@pytest.mark.slow
def test_lifelong_quick_runs_and_reports_recovery_with_markers(tmp_path):
    cfg = {**config("experiment=lifelong/lifelong_quick", "workers=2"), "out": str(tmp_path)}
    run_sweep(cfg, tmp_path, echo=quiet)
    report = write_report(tmp_path, resamples=200)
    table = pd.read_csv(report / "recovery.csv")
    assert set(table.composition) == {"multi_given", "multi_told", "multi_learned", "silent_n23"}
    assert (table.step == 2000).all() and (table.seeds == 2).all()
    text = (report / "report.md").read_text()
    assert "Recovery after events" in text and "rate_around_events.png" in text
    # told the swap, the Multi-Shepherd scores after it; never told, it loses points
    after = table.set_index(["composition", "event"]).after_per_1000
    assert after[("multi_told", "swap@2000")] > 10 > 0 > after[("multi_given", "swap@2000")]


@pytest.mark.slow
def test_lifelong_maze_moves_the_goal_region_on_the_numpy_maze(tmp_path):
    cfg = config(
        "experiment=lifelong/lifelong_maze",
        "env.name=pointmass",
        "steps=1200",
        "seeds=1",
        "report=false",
        "workers=1",
        "experiment.compositions=[{preset: maze_shepherd, name: N10}, {kind: scripted}]",
        "env.events=[{step: 600, maze_map: [[1, 1, 1, 1, 1], [1, 0, 0, 0, 1], [1, 1, 1, 0, 1],"
        " [1, g, 0, g, 1], [1, 1, 1, 1, 1]]}]",
    )
    run_sweep({**cfg, "out": str(tmp_path)}, tmp_path, echo=quiet)
    steps = pd.read_parquet(tmp_path / "runs/agent=scripted/seed=0/steps.parquet")
    # the scripted controller reaches goals in both regions: its walls did not move
    assert steps.green[:600].sum() >= 5 and steps.green[600:].sum() >= 5


def test_a_wall_switch_is_refused_to_the_scripted_controller():
    from shepherd.harness.schema import ConfigError

    with pytest.raises(ConfigError, match="plans its paths on the walls"):
        config(
            "experiment=lifelong/lifelong_maze",
            "env.name=pointmass",
            "experiment.compositions=[{kind: scripted}]",
            "env.events=[{step: 600, maze_map: [[1, 1, 1, 1, 1], [1, 0, 0, 0, 1], [1, 0, 1, 0, 1],"
            " [1, 0, 0, 0, 1], [1, 1, 1, 1, 1]]}]",
        )


@pytest.mark.skipif(not HAS_SB3, reason="needs the deep extra")
@pytest.mark.slow
def test_a_deep_run_plays_the_swap_from_its_step_on():
    from shepherd.agents.deep import run_one
    from shepherd.harness.events import task_events
    from shepherd.harness.kinds.deep import deep_settings
    from shepherd.lifelong.task import ScheduledEnv

    cfg = config("agent=dqn", "steps=1500")
    env = {**cfg["env"], "events": [{"step": 700, "swap": True}]}
    events = task_events(env)
    settings = deep_settings({**cfg["agent"], "sb3_kwargs": {"learning_starts": 200}})
    plain = run_one(settings, rules_of(cfg["env"]), 3, 1500)
    swapped = run_one(
        settings, rules_of(env), 3, 1500, wrap=lambda game: ScheduledEnv(game, events)
    )
    assert (plain.reward[:700] == swapped.reward[:700]).all()
    assert (plain.green[:700] == swapped.green[:700]).all()
    # from the swap on the net sees other colours, so it acts and scores otherwise
    assert (plain.reward[700:] != swapped.reward[700:]).any()
