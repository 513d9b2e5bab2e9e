"""tracking=tensorboard and tracking=mlflow, through `shepherd-run` subprocesses: one tracked
run per stored run whose curves are the stored steps' windowed sums, logged once, and
changing nothing in the store."""

import importlib.util
import json
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from shepherd.harness.checks import check
from shepherd.harness.schema import ConfigError
from shepherd.harness.store import run_dir
from shepherd.harness.tracking import tracker
from tests.helpers import composed, files_of, refused, shepherd_run

STEPS, EVERY = 350, 100  # a last window of 50 steps
RUN = ("experiment=single", "seeds=2", f"steps={STEPS}", "workers=1", "report=false")
TAGS = ("reward", "greens", "reds", "resets", "cumulative_reward")


def stored_sums(out: Path, agent: str, seed: int) -> dict[str, list[float]]:
    """The windowed sums computed here from the stored steps.parquet, by a plain loop."""
    frame = pq.read_table(run_dir(out, agent, seed) / "steps.parquet").to_pandas()
    sums = {tag: [] for tag in TAGS}
    for start in range(0, len(frame), EVERY):
        window = frame.iloc[start : start + EVERY]
        sums["reward"].append(float(window.reward.astype(float).sum()))
        sums["greens"].append(float(window.green.sum()))
        sums["reds"].append(float(window.red.sum()))
        sums["resets"].append(float(window.reset.sum()))
    sums["cumulative_reward"] = list(np.cumsum(sums["reward"]))
    return sums


def sweep(tmp_path: Path, name: str, *args) -> Path:
    out = tmp_path / name
    result = shepherd_run(*RUN, f"tracking.every={EVERY}", f"out={out}", *args, cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert "tracking:" not in result.stderr
    return out


@pytest.fixture(scope="module")
def tensorboard_out(tmp_path_factory) -> Path:
    pytest.importorskip("tensorboard")
    return sweep(tmp_path_factory.mktemp("tb"), "tb", "tracking=tensorboard")


def accumulator(folder: Path):
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    events = EventAccumulator(str(folder))
    events.Reload()
    return events


@pytest.mark.slow
def test_tensorboard_has_one_run_per_seed_with_the_stored_sums(tensorboard_out):
    root = tensorboard_out / "tensorboard"
    assert sorted(str(p.relative_to(root)) for p in root.glob("*/*")) == [
        "N7/seed=0",
        "N7/seed=1",
    ]
    for seed in (0, 1):
        events = accumulator(root / "N7" / f"seed={seed}")
        assert sorted(events.Tags()["scalars"]) == sorted(TAGS)
        want = stored_sums(tensorboard_out, "N7", seed)
        for tag in TAGS:
            points = events.Scalars(tag)
            assert [p.step for p in points] == [100, 200, 300, 350]
            assert [p.value for p in points] == pytest.approx(want[tag], abs=1e-4)
        # the config as hyperparameters (the hparams plugin) and as text
        assert {"_hparams_/session_start_info", "config"} <= set(events.Tags()["tensors"])
        text = events.Tensors("config")[0].tensor_proto.string_val[0].decode()
        assert f"seed: {seed}" in text and "agent.kind: shepherd" in text
        assert f"steps: {STEPS}" in text


@pytest.mark.slow
def test_a_resumed_sweep_logs_only_the_runs_it_finishes(tensorboard_out, tmp_path):
    out = tmp_path / "tb"
    import shutil

    shutil.copytree(tensorboard_out, out)
    before = {str(p.relative_to(out)): p.read_bytes() for p in out.glob("tensorboard/**/*.*")}
    result = shepherd_run(
        *RUN,
        "seeds=3",
        f"tracking.every={EVERY}",
        "tracking=tensorboard",
        f"out={out}",
        cwd=tmp_path,
    )
    assert result.returncode == 0, result.stderr
    after = {str(p.relative_to(out)): p.read_bytes() for p in out.glob("tensorboard/**/*.*")}
    new = set(after) - set(before)
    assert len(new) == 1 and next(iter(new)).startswith("tensorboard/N7/seed=2/events.out")
    assert {k: after[k] for k in before} == before  # seeds 0 and 1 untouched, not doubled
    assert [p.step for p in accumulator(out / "tensorboard/N7/seed=2").Scalars("reward")] == [
        100,
        200,
        300,
        350,
    ]


@pytest.mark.slow
def test_tracking_changes_no_stored_byte_and_none_writes_nothing(tensorboard_out, tmp_path):
    plain = sweep(tmp_path, "plain")  # tracking=none, the default
    assert files_of(plain) == files_of(tensorboard_out)
    for seed in (0, 1):
        tracked, untracked = (
            json.loads((run_dir(o, "N7", seed) / "_run.json").read_text())
            for o in (tensorboard_out, plain)
        )
        assert tracked["hash"] == untracked["hash"]
    assert sorted(p.name for p in plain.iterdir()) == [".lock", "experiment.json", "runs"]


@pytest.mark.slow
def test_a_tracking_failure_is_one_line_and_keeps_the_results(tmp_path):
    pytest.importorskip("tensorboard")
    blocker = tmp_path / "a-file"
    blocker.write_text("not a folder")
    out = tmp_path / "out"
    result = shepherd_run(
        *RUN, "tracking=tensorboard", f"tracking.dir={blocker}/tb", f"out={out}", cwd=tmp_path
    )
    assert result.returncode == 0, result.stderr
    lines = [line for line in result.stderr.splitlines() if line.startswith("tracking:")]
    assert len(lines) == 1 and f"could not log N7/seed=0 to {blocker}/tb" in lines[0]
    assert "Traceback" not in result.stderr
    assert "2 run(s) finished" in result.stdout
    assert len(files_of(out)) == 2


@pytest.mark.slow  # MLflow builds its SQLite store's tables: 10-20 s
def test_mlflow_has_one_run_per_seed_with_params_and_the_stored_sums(tmp_path):
    pytest.importorskip("mlflow")
    pytest.importorskip("sqlalchemy")
    from mlflow.tracking import MlflowClient

    out = sweep(tmp_path, "ml", "tracking=mlflow", "tracking.experiment=tracked")
    database = out / "mlruns" / "mlflow.db"
    assert database.is_file()
    client = MlflowClient(tracking_uri=f"sqlite:///{database}")
    experiment = client.get_experiment_by_name("tracked")
    # all of it in the results folder: nothing in the working directory (MLflow's default)
    assert experiment.artifact_location == (out / "mlruns" / "artifacts").as_uri()
    assert [p.name for p in tmp_path.iterdir()] == ["ml"]
    runs = client.search_runs([experiment.experiment_id])
    assert sorted(r.info.run_name for r in runs) == ["N7/seed=0", "N7/seed=1"]
    for run in runs:
        seed = int(run.data.params["seed"])
        meta = json.loads((run_dir(out, "N7", seed) / "_run.json").read_text())
        assert run.info.status == "FINISHED"
        assert run.data.params["hash"] == meta["hash"] == run.data.tags["shepherd.hash"]
        assert run.data.params["steps"] == str(STEPS)
        assert run.data.params["agent.kind"] == "shepherd"
        assert run.data.params["env.name"] == "waterworld"
        want = stored_sums(out, "N7", seed)
        for tag in TAGS:
            history = sorted(client.get_metric_history(run.info.run_id, tag), key=lambda m: m.step)
            assert [m.step for m in history] == [100, 200, 300, 350]
            assert [m.value for m in history] == pytest.approx(want[tag], abs=1e-4)
    # logging the same stored runs again (a resumed sweep's, or a copied folder's) adds none
    cfg = composed(*RUN, "tracking=mlflow", "tracking.experiment=tracked", f"out={out}")
    tracker(cfg, out).record({"spec": {"name": "N7"}, "seeds": [0, 1]})
    assert len(client.search_runs([experiment.experiment_id])) == 2


@pytest.mark.parametrize(
    "args,message",
    [
        (
            ["tracking.backend=wandb"],
            "tracking.backend must be one of none, tensorboard, mlflow; got 'wandb'",
        ),
        (["tracking=tensorboard", "tracking.every=0"], "tracking.every must be a positive integer"),
        (["progress_every=-1"], "progress_every must be a number of seconds >= 0, got -1"),
    ],
)
def test_a_bad_tracking_value_exits_2_before_anything_is_written(tmp_path, args, message):
    assert message in refused(*RUN, *args, f"out={tmp_path / 'x'}", cwd=tmp_path)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("backend,module", [("tensorboard", "tensorboard"), ("mlflow", "mlflow")])
def test_a_missing_package_names_the_extra(monkeypatch, backend, module):
    real = importlib.util.find_spec
    monkeypatch.setattr(
        importlib.util, "find_spec", lambda name, *a: None if name == module else real(name, *a)
    )
    with pytest.raises(ConfigError, match=rf"pip install 'shepherd-rl\[{backend}\]'"):
        check(composed(f"tracking={backend}"))


@pytest.mark.slow
def test_ray_sweeps_are_tracked_the_same(tmp_path):
    pytest.importorskip("tensorboard")
    ray = pytest.importorskip("ray")
    from shepherd.harness.sweep import run_sweep
    from tests.helpers import config, quiet

    out = tmp_path / "ray"
    cfg = config(*RUN, "backend=ray", "tracking=tensorboard", f"tracking.every={EVERY}")
    ray.init(num_cpus=1, include_dashboard=False, log_to_driver=False)
    try:
        outcome = run_sweep(cfg, out, echo=quiet)
    finally:
        ray.shutdown()
    assert len(outcome.finished) == 2 and not outcome.failed
    for seed in (0, 1):
        points = accumulator(out / "tensorboard" / "N7" / f"seed={seed}").Scalars("greens")
        assert [p.value for p in points] == stored_sums(out, "N7", seed)["greens"]


def test_a_redone_run_replaces_its_tensorboard_run(tmp_path):
    pytest.importorskip("tensorboard")
    from shepherd.harness.tracking import TensorBoardSink, TrackedRun

    sink = TensorBoardSink(tmp_path)
    steps = np.array([10, 20])
    for digest, reward in (("aaaa", [1.0, 2.0]), ("bbbb", [5.0, 0.0])):
        series = {tag: np.array(reward) for tag in TAGS}
        run = TrackedRun("N7", 3, digest, {"seed": 3, "agent.resolutions": [7]}, steps, series)
        assert not sink.logged(run)
        sink.log(run)
        assert sink.logged(run)
    files = [p.name for p in (tmp_path / "N7" / "seed=3").iterdir()]
    assert len(files) == 1 and files[0].endswith(".shepherd-bbbb")
    points = accumulator(tmp_path / "N7" / "seed=3").Scalars("reward")
    assert [(p.step, p.value) for p in points] == [(10, 5.0), (20, 0.0)]
