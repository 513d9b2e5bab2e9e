"""tracking=tensorboard and tracking=mlflow: one tracked run per stored run, logged from
the worker as it runs (real wall times, an hparams session with its status), whose curves
are the stored steps' windowed sums, logged once, and changing nothing in the store."""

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
from tests.helpers import composed, config, files_of, refused, shepherd_run

#: one worker runs this module, so its module-scoped fixture is built once
pytestmark = pytest.mark.xdist_group("test_tracking")

STEPS, EVERY = 350, 100  # a last window of 50 steps
RUN = ("experiment=single", "seeds=2", f"steps={STEPS}", "workers=1", "report=false")
TAGS = (
    "charts/reward",
    "counts/greens",
    "counts/reds",
    "counts/resets",
    "charts/cumulative_reward",
)


def stored_sums(out: Path, agent: str, seed: int) -> dict[str, list[float]]:
    """The windowed sums computed here from the stored steps.parquet, by a plain loop."""
    frame = pq.read_table(run_dir(out, agent, seed) / "steps.parquet").to_pandas()
    sums = {tag: [] for tag in TAGS}
    for start in range(0, len(frame), EVERY):
        window = frame.iloc[start : start + EVERY]
        sums["charts/reward"].append(float(window.reward.astype(float).sum()))
        sums["counts/greens"].append(float(window.green.sum()))
        sums["counts/reds"].append(float(window.red.sum()))
        sums["counts/resets"].append(float(window.reset.sum()))
    sums["charts/cumulative_reward"] = list(np.cumsum(sums["charts/reward"]))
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
    """TensorBoard's own reader of a run folder (scalars as tensors, as its server reads)."""
    from tensorboard.backend.event_processing.plugin_event_accumulator import EventAccumulator

    events = EventAccumulator(str(folder))
    events.Reload()
    return events


def points(folder: Path, tag: str) -> list[tuple[int, float, float]]:
    """(step, value, wall time) of a scalar tag of a TensorBoard run folder."""
    from tensorboard.util.tensor_util import make_ndarray

    return [
        (e.step, float(make_ndarray(e.tensor_proto)), e.wall_time)
        for e in accumulator(folder).Tensors(tag)
    ]


def session_status(folder: Path) -> str:
    """The hparams plugin's session status of a run folder (STATUS_SUCCESS, ...)."""
    from tensorboard.plugins.hparams import api_pb2, plugin_data_pb2

    content = accumulator(folder).SummaryMetadata("_hparams_/session_end_info").plugin_data
    data = plugin_data_pb2.HParamsPluginData.FromString(content.content)
    return api_pb2.Status.Name(data.session_end_info.status)


@pytest.mark.slow
def test_tensorboard_has_one_run_per_seed_with_the_stored_sums(tensorboard_out):
    root = tensorboard_out / "tensorboard"
    assert sorted(str(p.relative_to(root)) for p in root.glob("*/*")) == [
        "N7/seed=0",
        "N7/seed=1",
    ]
    for seed in (0, 1):
        folder = root / "N7" / f"seed={seed}"
        events = accumulator(folder)
        tags = set(events.Tags()["tensors"])
        assert set(TAGS) <= tags  # grouped: charts/ and counts/
        want = stored_sums(tensorboard_out, "N7", seed)
        for tag in TAGS:
            got = points(folder, tag)
            assert [p[0] for p in got] == [100, 200, 300, 350]
            assert [p[1] for p in got] == pytest.approx(want[tag], abs=1e-4)
        # each point at the time the worker got there, not one time for the whole run
        walls = [p[2] for p in points(folder, "charts/reward")]
        assert walls == sorted(walls) and len(set(walls)) == len(walls)
        # the config as hyperparameters (the hparams plugin, its session ended) and as text
        assert {"_hparams_/session_start_info", "_hparams_/session_end_info", "config"} <= tags
        assert session_status(folder) == "STATUS_SUCCESS"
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
    assert "tracking:" not in result.stderr  # the two finished runs are tracked already
    after = {str(p.relative_to(out)): p.read_bytes() for p in out.glob("tensorboard/**/*.*")}
    new = sorted(set(after) - set(before))
    assert len(new) == 2 and all(n.startswith("tensorboard/N7/seed=2/") for n in new)
    assert {k: after[k] for k in before} == before  # seeds 0 and 1 untouched, not doubled
    got = points(out / "tensorboard/N7/seed=2", "charts/reward")
    assert [p[0] for p in got] == [100, 200, 300, 350]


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

    args = [a for a in RUN if a != "report=false"]  # the report too, as artifacts
    out = tmp_path / "ml"
    result = shepherd_run(
        *args,
        f"tracking.every={EVERY}",
        f"out={out}",
        "tracking=mlflow",
        "tracking.experiment=tracked",
        cwd=tmp_path,
    )
    assert result.returncode == 0, result.stderr
    # no MLflow or alembic INFO lines (its database's creation) on the console
    assert "INFO" not in result.stderr + result.stdout and "tracking:" not in result.stderr
    database = out / "mlruns" / "mlflow.db"
    assert database.is_file()
    client = MlflowClient(tracking_uri=f"sqlite:///{database}")
    experiment = client.get_experiment_by_name("tracked")
    # all of it in the results folder: nothing in the working directory (MLflow's default)
    assert experiment.artifact_location == (out / "mlruns" / "artifacts").as_uri()
    assert [p.name for p in tmp_path.iterdir()] == ["ml"]
    runs = {r.info.run_name: r for r in client.search_runs([experiment.experiment_id])}
    assert sorted(runs) == ["N7/seed=0", "N7/seed=1", "report"]
    # the report (report.html, figures) as the experiment's artifacts
    report = [a.path for a in client.list_artifacts(runs.pop("report").info.run_id)]
    assert "report.html" in report and any(p.endswith(".png") for p in report)
    for run in runs.values():
        seed = int(run.data.params["seed"])
        meta = json.loads((run_dir(out, "N7", seed) / "_run.json").read_text())
        assert run.info.status == "FINISHED"
        assert run.data.params["hash"] == meta["hash"] == run.data.tags["shepherd.hash"]
        assert run.data.params["steps"] == str(STEPS)
        assert run.data.params["agent.kind"] == "shepherd"
        assert run.data.params["env.name"] == "waterworld"
        # what ran it: MLflow's git source tag and the command
        commit = meta["versions"]["git_commit"]
        assert run.data.tags.get("mlflow.source.git.commit") == commit
        command = run.data.tags["shepherd.command"]
        assert command.startswith("shepherd-run ") and "tracking=mlflow" in command
        want = stored_sums(out, "N7", seed)
        for tag in TAGS:
            history = sorted(client.get_metric_history(run.info.run_id, tag), key=lambda m: m.step)
            assert [m.step for m in history] == [100, 200, 300, 350]
            assert [m.value for m in history] == pytest.approx(want[tag], abs=1e-4)
        stamps = [m.timestamp for m in client.get_metric_history(run.info.run_id, TAGS[0])]
        assert len(set(stamps)) > 1  # logged as the run went
    # logging the same stored runs again (a resumed sweep's, or a copied folder's) adds none
    cfg = composed(*RUN, "tracking=mlflow", "tracking.experiment=tracked", f"out={out}")
    tracker(cfg, out).record({"spec": {"name": "N7"}, "seeds": [0, 1]})
    assert len(client.search_runs([experiment.experiment_id])) == 3


@pytest.mark.slow  # it waits out MLflow's connection: 12-14 s
def test_an_unreachable_tracking_server_costs_seconds_and_one_line(tmp_path):
    pytest.importorskip("mlflow")
    import socket
    import time

    from mlflow.tracking import MlflowClient  # noqa: F401  (imported before the clock starts)

    from shepherd.harness.sweep import run_sweep

    # a server that takes the connection and never answers (no connection refused at once)
    silent = socket.socket()
    silent.bind(("127.0.0.1", 0))
    silent.listen(8)
    uri = f"http://127.0.0.1:{silent.getsockname()[1]}"
    lines = []
    try:
        cfg = check(composed(*RUN, "tracking=mlflow", f"tracking.dir={uri}"))
        began = time.monotonic()
        assert tracker(cfg, tmp_path / "out", echo=lambda t, **k: lines.append(t)) is None
        took = time.monotonic() - began
        # MLflow alone waits 120 s on a request and retries it 7 times
        assert took < 20, took
        # the sweep itself goes on without tracking, and says so once
        outcome = run_sweep(cfg, tmp_path / "out", echo=lambda t, **k: lines.append(t))
    finally:
        silent.close()
    said = [line for line in lines if line.startswith("tracking:")]
    assert len(said) == 2 and all(f"cannot reach MLflow at {uri}" in line for line in said)
    assert len(outcome.finished) == 2 and not outcome.failed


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
        got = points(out / "tensorboard" / "N7" / f"seed={seed}", "counts/greens")
        assert [p[1] for p in got] == stored_sums(out, "N7", seed)["counts/greens"]


def _batch(steps=300, digest="aaaa"):
    """A planned batch's shape, for LiveBatch alone."""
    spec = {"name": "N7", "kind": "shepherd", "resolutions": [7]}
    return {"spec": spec, "env": {"name": "waterworld"}, "steps": steps, "seeds": [3]} | {
        "hashes": [digest]
    }


class _Trace:
    def __init__(self, reward):
        column = np.asarray(reward, np.float32)[:, None]
        self.reward, self.green = column, (column > 0).astype(np.int8)
        self.red, self.reset = (column < 0).astype(np.int8), np.zeros_like(column, bool)


def test_a_failed_batch_ends_its_session_failed_and_a_retry_replaces_it(tmp_path):
    pytest.importorskip("tensorboard")
    from shepherd.harness.tracking import LiveBatch, TensorBoardSink

    spec = {**TensorBoardSink(tmp_path).spec(), "every": 100, "tags": {}}
    folder = tmp_path / "N7" / "seed=3"
    trace = _Trace([1.0] * 150 + [-1.0] * 150)
    live = LiveBatch(spec, _batch())
    live(trace, 100)
    live(trace, 200)
    live.abort()  # the batch raised
    assert live.error is None and session_status(folder) == "STATUS_FAILURE"
    assert [p[:2] for p in points(folder, "charts/reward")] == [(100, 100.0), (200, 0.0)]
    # tried again (a resumed sweep): the failed try's file goes, the run is logged whole
    again = LiveBatch(spec, _batch())
    again.finish(trace)
    assert again.tracked == [3] and session_status(folder) == "STATUS_SUCCESS"
    assert len(list(folder.glob("events.out.tfevents.*"))) == 1
    got = [p[:2] for p in points(folder, "charts/reward")]
    assert got == [(100, 100.0), (200, 0.0), (300, -100.0)]
    # logged whole: a third try logs nothing
    third = LiveBatch(spec, _batch())
    assert third.open == {}


def test_a_redone_run_replaces_its_tensorboard_run(tmp_path):
    pytest.importorskip("tensorboard")
    from shepherd.harness.tracking import LiveBatch, TensorBoardSink

    spec = {**TensorBoardSink(tmp_path).spec(), "every": 10, "tags": {}}
    for digest, reward in (("aaaa", [1.0] * 10 + [2.0] * 10), ("bbbb", [5.0] * 10 + [0.0] * 10)):
        live = LiveBatch(spec, _batch(steps=20, digest=digest))
        live.finish(_Trace(np.asarray(reward) / 10))
    files = sorted(p.name for p in (tmp_path / "N7" / "seed=3").iterdir())
    assert len(files) == 2 and files[1].endswith(".shepherd-bbbb") and "bbbb" in files[0]
    got = [p[:2] for p in points(tmp_path / "N7" / "seed=3", "charts/reward")]
    assert got == [(10, pytest.approx(5.0)), (20, 0.0)]


def _watched_batch(tmp_path, *overrides, every: int):
    """A planned batch of the config `overrides` and the task that runs it tracked live."""
    from shepherd.harness.plan import plan

    cfg = config(*overrides, "tracking=tensorboard", f"tracking.every={every}")
    out = tmp_path / "out"
    batch = plan(cfg, out).batches[0]
    return out, (batch, str(out), {}, tracker(cfg, out).spec())


def test_points_show_while_the_run_trains(tmp_path):
    pytest.importorskip("tensorboard")
    import time

    from shepherd.harness.sweep import execute_batch
    from shepherd.harness.tracking import FLUSH_SECONDS

    out, task = _watched_batch(
        tmp_path, "experiment=single", "seeds=1", "steps=4000", "workers=1", every=500
    )
    folder = out / "tensorboard" / "N7" / "seed=0"
    seen = []

    def progress(n):  # every 1,000 steps, from inside the batch
        if seen:
            return
        deadline = time.monotonic() + FLUSH_SECONDS + 5
        while time.monotonic() < deadline:
            if folder.is_dir() and points(folder, "charts/reward"):
                seen.extend(p[0] for p in points(folder, "charts/reward"))
                return
            time.sleep(0.5)

    result = execute_batch(task, progress)
    assert result["ok"] and result["tracked"] == [0]
    assert seen and max(seen) < 4000  # points were there before the run ended
    assert [p[0] for p in points(folder, "charts/reward")] == list(range(500, 4001, 500))


@pytest.mark.slow  # sb3's DQN on 600 steps
def test_a_deep_run_is_logged_as_it_trains(tmp_path):
    pytest.importorskip("stable_baselines3")
    pytest.importorskip("tensorboard")
    from shepherd.harness.sweep import execute_batch

    out, task = _watched_batch(
        tmp_path, "experiment=single", "agent=dqn", "seeds=1", "steps=600", every=200
    )
    calls = []
    from shepherd.harness import tracking

    real = tracking.LiveBatch.update

    def update(self, i, columns, done):
        calls.append(done)
        return real(self, i, columns, done)

    tracking.LiveBatch.update = update
    try:
        result = execute_batch(task)
    finally:
        tracking.LiveBatch.update = real
    assert result["ok"] and result["tracked"] == [0], result
    assert calls[:3] == [200, 400, 600]  # from sb3's loop, every tracking.every steps
    folder = out / "tensorboard" / "dqn" / "seed=0"
    got = points(folder, "charts/reward")
    assert [p[0] for p in got] == [200, 400, 600]
    assert [p[1] for p in got] == pytest.approx(
        [sum(v) for v in np.split(stored_rewards(out, "dqn", 0), 3)], abs=1e-4
    )


def stored_rewards(out: Path, agent: str, seed: int) -> np.ndarray:
    return pq.read_table(run_dir(out, agent, seed) / "steps.parquet").column("reward").to_numpy()


def test_tracking_added_to_a_finished_folder_logs_its_runs_and_says_so(tmp_path):
    pytest.importorskip("tensorboard")
    from shepherd.harness.sweep import run_sweep
    from tests.helpers import config, quiet

    out = tmp_path / "out"
    run_sweep(config(*RUN), out, echo=quiet)  # untracked
    stored = files_of(out)
    tracked = config(*RUN, "tracking=tensorboard", f"tracking.every={EVERY}")
    lines = []
    outcome = run_sweep(tracked, out, echo=lambda t, **k: lines.append(t))
    assert not outcome.finished and len(outcome.skipped) == 2  # nothing to run
    said = [line for line in lines if line.startswith("tracking:")]
    assert said == [
        f"tracking: logged 2 finished run(s) that were not tracked yet to {out / 'tensorboard'}"
    ]
    for seed in (0, 1):
        folder = out / "tensorboard" / "N7" / f"seed={seed}"
        got = points(folder, "charts/reward")
        assert [p[1] for p in got] == pytest.approx(stored_sums(out, "N7", seed)["charts/reward"])
        assert session_status(folder) == "STATUS_SUCCESS"
        walls = [p[2] for p in got]  # spread over the run's recorded wall time, in order
        assert walls == sorted(walls)
    assert files_of(out) == stored  # nothing stored changed
    # once tracked, a rerun logs and says nothing
    before = sorted(p.name for p in (out / "tensorboard").rglob("*"))
    lines.clear()
    run_sweep(tracked, out, echo=lambda t, **k: lines.append(t))
    assert not [line for line in lines if line.startswith("tracking:")]
    assert sorted(p.name for p in (out / "tensorboard").rglob("*")) == before


def test_logs_or_runs_inside_a_results_folders_runs_are_refused(tmp_path):
    from shepherd.harness.checks import check_places
    from shepherd.harness.sweep import run_sweep
    from tests.helpers import quiet

    other = tmp_path / "other"
    (other / "runs").mkdir(parents=True)
    (other / "experiment.json").write_text("{}")
    cfg = check(composed(*RUN))
    for out in (other / "runs", other / "runs" / "agent=N7"):
        with pytest.raises(ConfigError, match=r"out=.* lies inside .*other/runs, the runs/ of"):
            run_sweep(cfg, out, echo=quiet)
    assert sorted(p.name for p in other.rglob("*")) == ["experiment.json", "runs"]
    pytest.importorskip("tensorboard")  # the tracked half checks configs that need both
    pytest.importorskip("mlflow")
    tracked = check(composed(*RUN, "tracking=tensorboard", f"tracking.dir={other}/runs/tb"))
    with pytest.raises(ConfigError, match=r"tracking.dir=.* lies inside .*other/runs"):
        check_places(tracked, tmp_path / "mine")
    own = check(composed(*RUN, "tracking=mlflow", f"tracking.dir={tmp_path}/mine/runs/ml"))
    with pytest.raises(ConfigError, match=r"by default they go to .*mine/mlruns\)$"):
        check_places(own, tmp_path / "mine")  # its own runs/, before it has experiment.json
    check_places(own, tmp_path / "elsewhere")
    check_places(check(composed(*RUN, "tracking=mlflow", "tracking.dir=sqlite:///x.db")), other)
