"""The report says what was run: overrides, config against its preset, versions, machine;
figures also as SVG; a warning on compositions of few seeds."""

import re
import xml.etree.ElementTree as ET

import numpy as np
import pandas as pd
import pytest
from helpers import config, shepherd_run

from shepherd.harness.compose import compositions
from shepherd.harness.store import steps_table, write_json, write_run
from shepherd.report import write_report
from shepherd.report.provenance import config_differences, starts_of
from shepherd.report.stats import bootstrap_mean_ci


def fake_folder(out, seeds: dict, steps=1000, extra=None):
    """A results folder of shepherd compositions {name: seed count} with made-up rewards."""
    write_json(out / "experiment.json", {"config": {"steps": steps}, **(extra or {})})
    for k, (name, count) in enumerate(seeds.items()):
        for seed in range(count):
            reward = np.zeros(steps, np.float32)
            reward[seed + k :: 50] = 1.0
            write_run(
                out,
                name,
                seed,
                steps_table(reward, reward > 0, np.zeros(steps), np.zeros(steps, bool)),
                {
                    "config": {"agent": {"kind": "shepherd", "resolutions": [7]}, "steps": steps},
                    "wall_seconds": 2.0,
                    "batch_seeds": list(range(count)),
                    "kernels": "numba",
                    "hash": "x",
                },
            )
    return out


@pytest.mark.slow
def test_the_report_lists_the_overrides_and_config_changes_of_a_real_shepherd_run(tmp_path):
    overrides = ["experiment=single", "steps=300", "seeds=2", "agent.alpha=0.3", "agent.gamma=0.9"]
    done = shepherd_run(*overrides, "workers=1", f"out={tmp_path / 'x'}", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    md = (tmp_path / "x" / "report" / "report.md").read_text()
    section = md[md.index("## Provenance") :]
    line = next(x for x in section.splitlines() if x.startswith("- Overrides:"))
    assert line == f"- Overrides: `{' '.join(overrides)} workers=1 out={tmp_path / 'x'}`"
    assert "- Groups: agent=shepherd, env=waterworld, experiment=single" in section
    row = next(x for x in section.splitlines() if x.lstrip().startswith("N7 "))
    # exactly the two keys changed from conf/agent/shepherd.yaml (alpha 0.2, gamma 0.8)
    assert row.split("shepherd ", 1)[1].strip() == "alpha: 0.2 -> 0.3; gamma: 0.8 -> 0.9"
    assert re.search(r"- Code: git commit [0-9a-f]{40} \((clean|dirty)", section)
    assert "numpy " in section and "- Machine: " in section


def test_the_diff_shows_exactly_the_keys_changed_from_each_start():
    cfg = config(
        "experiment=single",
        "experiment.compositions=[{preset: multi_3_7_23, alpha: 0.4}, {kind: monolithic},"
        " {resolutions: [5], velocity_bins: 1}, {preset: plain, kind: multi, resolutions: [3, 7]}]",
    )
    starts = starts_of(cfg, {"agent": "shepherd"})
    found = {s["name"]: config_differences(s, starts[s["name"]][1]) for s in compositions(cfg)}
    presets = {name: p for name, (p, _) in starts.items()}
    assert presets == {
        "multi_3_7_23": "multi_3_7_23",
        "monolithic": "monolithic",
        "N5": "shepherd",
        "multi_3_7": "plain",
    }
    assert set(found["multi_3_7_23"]) == {"alpha"} and found["multi_3_7_23"]["alpha"][1] == 0.4
    assert found["monolithic"] == {}
    assert found["N5"] == {"resolutions": ([7], [5]), "velocity_bins": (3, 1)}
    assert set(found["multi_3_7"]) == {"kind", "resolutions"}


def test_a_folder_without_an_invocation_says_not_recorded(tmp_path):
    md = (write_report(fake_folder(tmp_path, {"N7": 5}), resamples=50) / "report.md").read_text()
    section = md[md.index("## Provenance") :]
    assert "- Command line and overrides: not recorded" in section
    assert re.search(r"N7\s+5\s+0-4\s+numba\s+2.0\s+2.0\s+not recorded\s+not recorded", section)


@pytest.mark.slow
def test_every_figure_is_also_an_svg_that_parses(tmp_path):
    out = write_report(fake_folder(tmp_path, {"N7": 2}), window=50, resamples=50)
    pngs = sorted(out.glob("*.png"))
    assert [p.name for p in pngs] == ["cumulative_reward.png", "per_step_reward.png"]
    for png in pngs:
        root = ET.parse(png.with_suffix(".svg")).getroot()
        assert root.tag.endswith("svg") and len(list(root.iter())) > 50
    first = (out / "per_step_reward.svg").read_bytes()
    again = write_report(tmp_path, window=50, resamples=50)
    assert (again / "per_step_reward.svg").read_bytes() == first  # no date, fixed ids


def test_few_seeds_are_flagged_with_what_their_interval_is(tmp_path):
    out = write_report(fake_folder(tmp_path, {"A": 3, "B": 5}), window=50, resamples=200)
    md = (out / "report.md").read_text()
    warning = (
        "(!) 3 seeds: the 95% interval is the seeds' min to max, not a confidence interval: A."
    )
    assert md.count(warning) == 1  # under the table (the figures' legends say it too)
    assert "A (!)" in md and "B (!)" not in md and "5 seeds" not in md
    assert warning in (out / "report.html").read_text().replace("&#x27;", "'")
    assert pd.read_csv(out / "summary.csv")["composition"].tolist() == ["A", "B"]  # data as is


def test_the_three_seed_warning_is_what_the_bootstrap_does():
    totals = np.array([[3.0], [10.0], [4.0]])
    _, low, high = bootstrap_mean_ci(totals, np.random.default_rng(1), 2000)
    assert (low[0], high[0]) == (3.0, 10.0)
    five = np.array([[3.0], [10.0], [4.0], [6.0], [5.0]])
    _, low, high = bootstrap_mean_ci(five, np.random.default_rng(1), 2000)
    assert 3.0 < low[0] and high[0] < 10.0
