"""What a reader of a report sees is what it says: figure titles that fit and agree with
their legends, one few-seeds warning, CSV numbers without float noise, tables that do not
run off the page, provenance with steps, seeds and env, and a console summary without NaN
or a goal task's empty red column."""

import matplotlib
import numpy as np
import pandas as pd
import pytest
from test_provenance_report import fake_folder

from shepherd.harness.store import steps_table, write_json, write_run
from shepherd.report import write_report
from shepherd.report.console import console_summary
from shepherd.report.figures import plot_series
from shepherd.report.provenance import seed_ranges
from shepherd.report.stats import bands_note
from shepherd.report.write import boxed

matplotlib.use("Agg")

#: one worker runs this module, so its module-scoped report is written once
pytestmark = pytest.mark.xdist_group("test_report_reading")


@pytest.mark.parametrize(
    "counts, note",
    [
        ([1, 1], "no bands (1 seed each)"),
        ([2, 3], "bands: the seeds' min to max"),
        ([5, 20], "bands: 95% bootstrap CI over seeds"),
        ([3, 10], "bands: 95% bootstrap CI over seeds (min to max with 2-3 seeds)"),
        ([1, 2, 10], "bands: 95% bootstrap CI over seeds (min to max with 2-3 seeds, none with 1)"),
    ],
)
def test_a_figures_bands_are_named_as_its_legend_names_them(counts, note):
    assert bands_note(counts) == note


def test_a_long_title_beside_an_outside_legend_stays_inside_the_figure(tmp_path, monkeypatch):
    import matplotlib.pyplot as plt

    folder = fake_folder(tmp_path / "f", {"a_long_composition_name_x": 5, "another_long_one": 2})
    from shepherd.report.load import load
    from shepherd.report.tables import groups_of

    loaded = load(folder, 50, 100)
    titles = []
    monkeypatch.setattr(plt, "close", lambda fig: titles.append(fig))  # keep it to measure
    title = "Success rate per episode (solid; dotted: the goal touched at any step)"
    series = [(lambda r: r.rate, "", None), (lambda r: r.rate, "touched", ":")]
    groups = groups_of(loaded.runs)
    plot_series(
        groups, loaded.points, np.random.default_rng(0), 50, series, "y", title, tmp_path / "s.png"
    )
    fig = titles[0]
    renderer = fig.canvas.get_renderer()
    box, page = fig.axes[0].title.get_window_extent(renderer), fig.bbox
    assert page.x0 <= box.x0 and box.x1 <= page.x1, (box, page)
    text = fig.axes[0].title.get_text()
    assert "min to max with 2-3 seeds" in text.replace("\n", " ")
    assert "(min to max" in text.replace("\n", " ")


@pytest.fixture(scope="module")
def out(tmp_path_factory):
    """The report of a folder of two compositions of 3 and 5 seeds, for the tests that
    only read it (a report takes seconds: its figures)."""
    folder = fake_folder(tmp_path_factory.mktemp("reading"), {"A": 3, "B": 5})
    return write_report(folder, window=50, resamples=50)


def test_the_few_seeds_warning_is_given_once(out):
    warning = "(!) 3 seeds: the 95% interval is the seeds' min to max"
    assert (out / "report.md").read_text().count(warning) == 1
    page = (out / "report.html").read_text().replace("&#x27;", "'")
    assert page.count(warning) == 1


def test_the_report_csv_has_no_float_noise(out):
    text = (out / "summary.csv").read_text()
    numbers = [v for line in text.splitlines()[1:] for v in line.split(",")[1:]]
    assert all(len(v.split(".")[-1]) <= 10 for v in numbers if "." in v), text
    assert "99999" not in text and "00000001" not in text
    written = pd.read_csv(out / "summary.csv")
    assert written["seeds"].tolist() == [3, 5]


def test_float_noise_is_written_as_its_value(tmp_path):
    from shepherd.report.tables import CSV_FLOATS

    frame = pd.DataFrame({"x": [40.849999999999994, 0.16418719999999998, 12437.5]})
    frame.to_csv(tmp_path / "x.csv", index=False, float_format=CSV_FLOATS)
    assert (tmp_path / "x.csv").read_text().split() == ["x", "40.85", "0.1641872", "12437.5"]


def test_every_html_table_scrolls_in_its_box(out):
    page = (out / "report.html").read_text()
    assert page.count("<table") == page.count("<div class='wide'><table") >= 2
    assert ".wide{overflow-x:auto" in page and "th{overflow-wrap:anywhere}" in page
    assert boxed("<table></table>") == "<div class='wide'><table></table></div>"


def test_provenance_says_steps_seeds_and_env(tmp_path):
    env = {"name": "waterworld", "fps": 30, "events": []}
    cfg = {"steps": 300, "seeds": 3, "first_seed": 4, "env": env}
    write_json(tmp_path / "experiment.json", {"config": cfg})
    for seed in (4, 6):
        reward = np.zeros(300, np.float32)
        reward[seed::50] = 1.0
        table = steps_table(reward, reward > 0, np.zeros(300), np.zeros(300, bool))
        meta = {"config": {"agent": {"kind": "random"}, "env": env, "steps": 300}, "hash": "x"}
        write_run(tmp_path, "A", seed, table, meta)
    md = (write_report(tmp_path, window=50, resamples=50) / "report.md").read_text()
    assert "- Runs: 300 steps each; seeds 4-6 per composition" in md
    assert "- Env: waterworld: events=0, fps=30" in md
    assert seed_ranges([0, 1, 2, 5, 7, 8]) == "0-2, 5, 7-8" and seed_ranges([3]) == "3"
    section = md[md.index("## Provenance") :].splitlines()
    row = next(line for line in section if line.strip(" |").startswith("A "))
    assert " 4, 6 " in row, row  # the seeds the composition holds


def test_one_seed_prints_no_nan(tmp_path):
    text = console_summary(fake_folder(tmp_path, {"A": 1, "B": 2}))
    assert "NaN" not in text and "nan" not in text
    row_a = next(line for line in text.splitlines() if line.startswith("A "))
    assert row_a.split()[3] == "-"  # sd of one seed
    assert text.splitlines()[0].split() == ["seeds", "reward", "sd", "green", "red"]


def goal_folder(out, episodic: bool):
    """A PointMaze-like folder: composition M, 2 seeds; episodes of 100 steps when episodic,
    the first won and the second lost."""
    env = {"name": "pointmaze", "protocol": "episodic" if episodic else "lifelong"}
    write_json(out / "experiment.json", {"config": {"steps": 200, "env": env}})
    steps = 200
    for seed in range(2):
        green, success = np.zeros(steps), np.zeros(steps, bool)
        green[50] = 1
        success[99] = True
        reset = np.zeros(steps, bool)
        if episodic:
            reset[[99, 199]] = True
        table = steps_table(green.astype(np.float32), green, np.zeros(steps), reset, success)
        meta = {"config": {"agent": {"kind": "shepherd"}, "env": env, "steps": steps}, "hash": "x"}
        write_run(out, "M", seed, table, meta)
    return out


def test_a_goal_task_prints_goals_and_success_not_red(tmp_path):
    text = console_summary(goal_folder(tmp_path / "e", episodic=True))
    head, row = text.splitlines()[0].split(), text.splitlines()[2].split()
    assert head == ["seeds", "reward", "sd", "goals", "success"] and "red" not in text
    assert row[0] == "M" and row[4] == "1.0" and row[5] == "0.5", text
    lifelong = console_summary(goal_folder(tmp_path / "l", episodic=False))
    assert lifelong.splitlines()[0].split() == ["seeds", "reward", "sd", "goals"]
