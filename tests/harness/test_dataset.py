"""<out>/runs as one hive-partitioned dataset: pandas, pyarrow, DuckDB and polars read it with
their plain one-liners and get what `read_results` gets; an old folder (run.json,
events.parquet) is still read and resumed, and `shepherd-migrate` makes it a dataset."""

import os
import shutil
import warnings
from pathlib import Path

import pandas as pd
import pytest
from helpers import config, files_of, in_process, quiet, shepherd

from shepherd.harness.lock import folder_lock
from shepherd.harness.migrate import migrate
from shepherd.harness.store import (
    EVENTS_FILE,
    OLD_NAMES,
    RUN_META,
    read_results,
    read_sidecar,
    run_dir,
    scan,
)
from shepherd.harness.sweep import run_sweep

#: one worker runs this module, so its module-scoped fixture is built once
pytestmark = pytest.mark.xdist_group("test_dataset")

ROOT = Path(__file__).resolve().parents[2]
COMPS = (
    "experiment.compositions=[{kind: shepherd, resolutions: [5], name: given},"
    " {kind: shepherd, resolutions: [5], name: told, events: [{step: 150, swap: true}]}]"
)
COLUMNS = ["agent", "seed", "step", "reward", "green", "red", "reset"]
RUNS = [f"agent={a}/seed={s}" for a in ("given", "told") for s in (0, 1)]


def tidy(frame: pd.DataFrame) -> pd.DataFrame:
    """COLUMNS in one dtype each, sorted: readers differ in partition dtypes and row order."""
    frame = frame[COLUMNS].astype(
        {
            "agent": str,
            "seed": "int64",
            "step": "int64",
            "reward": "float32",
            "green": "int8",
            "red": "int8",
            "reset": bool,
        }
    )
    return frame.sort_values(["agent", "seed", "step"]).reset_index(drop=True)


def read_pandas(runs: Path) -> pd.DataFrame:
    return pd.read_parquet(runs)


def read_pyarrow(runs: Path) -> pd.DataFrame:
    import pyarrow.dataset as ds

    return ds.dataset(runs, partitioning="hive").to_table().to_pandas()


def read_duckdb(runs: Path) -> pd.DataFrame:
    duckdb = pytest.importorskip("duckdb")
    query = f"SELECT * FROM read_parquet('{runs}/*/*/steps.parquet', hive_partitioning = true)"
    return duckdb.sql(query).df()


def read_polars(runs: Path) -> pd.DataFrame:
    pl = pytest.importorskip("polars")
    return pl.read_parquet(f"{runs}/*/*/steps.parquet", hive_partitioning=True).to_pandas()


READERS = [read_pandas, read_pyarrow, read_duckdb, read_polars]


@pytest.fixture(scope="module")
def sweep(tmp_path_factory):
    """A finished sweep, 2 compositions (`told` with events) x 2 seeds; (cfg, folder)."""
    out = tmp_path_factory.mktemp("dataset") / "out"
    cfg = config("steps=300", "seeds=2", "workers=1", "report=false", COMPS)
    outcome = run_sweep({**cfg, "out": str(out)}, out, echo=quiet)
    assert sorted(outcome.finished) == RUNS and not outcome.failed
    return cfg, out


@pytest.fixture
def folder(sweep, tmp_path):
    """A copy of the sweep's folder, to change, and its config."""
    cfg, out = sweep
    copy = tmp_path / "out"
    shutil.copytree(out, copy)
    return {**cfg, "out": str(copy)}, copy


def make_old(out: Path) -> None:
    """Lay `out` out as before runs/ was a dataset: the sidecars under their old names."""
    for directory in sorted(out.glob("runs/*/*")):
        for new, old in OLD_NAMES.items():
            if (directory / new).exists():
                os.replace(directory / new, directory / old)


def shepherd_migrate(out: Path):
    return in_process("migrate", out)


@pytest.mark.slow
def test_the_sweep_writes_the_dataset_layout(sweep):
    _, out = sweep
    told = run_dir(out, "told", 0)
    assert sorted(p.name for p in told.iterdir()) == [
        "_events.parquet",
        "_run.json",
        "steps.parquet",
    ]
    assert sorted(p.name for p in run_dir(out, "given", 0).iterdir()) == [
        "_run.json",
        "steps.parquet",
    ]
    assert (RUN_META, EVENTS_FILE) == ("_run.json", "_events.parquet")
    assert scan(out).strays == []


@pytest.mark.parametrize("reader", READERS, ids=lambda r: r.__name__)
def test_every_reader_reads_runs_as_one_dataset_as_shepherd_does(sweep, reader):
    _, out = sweep
    ours = read_results(out, columns=COLUMNS[2:])
    assert len(ours) == 4 * 300 and sorted(set(ours.agent)) == ["given", "told"]
    theirs = reader(out / "runs")
    assert set(COLUMNS) <= set(theirs.columns) and "change" not in theirs.columns
    pd.testing.assert_frame_equal(tidy(theirs), tidy(ours))


def test_an_old_folder_is_read_and_resumed_then_migrated_into_a_dataset(folder):
    cfg, out = folder
    steps, frame = files_of(out), tidy(read_results(out))
    make_old(out)
    assert (run_dir(out, "told", 1) / "events.parquet").exists()
    with pytest.raises(Exception, match="run.json"):
        pd.read_parquet(out / "runs")  # why the sidecars were renamed
    with pytest.warns(
        UserWarning, match=r"6 old-named sidecar\(s\) \(e.g. .*run.json\), which `shepherd-mig"
    ):
        old = read_results(out)
    pd.testing.assert_frame_equal(tidy(old), frame)
    outcome = run_sweep(cfg, out, echo=quiet)  # resumed before migrating: nothing redone
    assert not outcome.finished and sorted(outcome.skipped) == RUNS
    assert not list(out.glob(f"runs/*/*/{RUN_META}"))

    result = shepherd_migrate(out)
    assert result.returncode == 0, result.stderr
    assert result.stdout.startswith("4 run folder(s) renamed to the dataset layout, 0 run(s) re")
    assert result.stderr == ""
    assert not list(out.glob("runs/*/*/run.json")) and not list(out.glob("runs/*/*/events.*"))
    assert len(list(out.glob(f"runs/*/*/{EVENTS_FILE}"))) == 2
    assert files_of(out) == steps  # the steps files' bytes never move
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no stray left to warn of
        pd.testing.assert_frame_equal(tidy(read_results(out)), frame)
    pd.testing.assert_frame_equal(tidy(pd.read_parquet(out / "runs")), frame)
    again = shepherd_migrate(out)  # idempotent
    assert again.returncode == 0 and again.stdout.startswith("0 run folder(s) renamed")
    outcome = run_sweep(cfg, out, echo=quiet)
    assert not outcome.finished and sorted(outcome.skipped) == RUNS


def test_a_migration_killed_between_two_renames_reads_and_is_finished_later(folder):
    cfg, out = folder
    frame = tidy(read_results(out))
    make_old(out)
    told = run_dir(out, "told", 0)
    os.replace(told / "events.parquet", told / EVENTS_FILE)  # killed before run.json's turn
    found = scan(out)
    assert len(found.runs) == 4 and not found.left_out
    with pytest.warns(UserWarning):
        pd.testing.assert_frame_equal(tidy(read_results(out)), frame)
    assert sorted(run_sweep(cfg, out, echo=quiet).skipped) == RUNS
    done = migrate(out)
    assert len(done.renamed) == 4 and not done.refused and not done.strays
    assert sorted(p.name for p in told.iterdir()) == [
        "_events.parquet",
        "_run.json",
        "steps.parquet",
    ]


def test_a_reader_racing_a_migration_never_sees_a_missing_record(folder, monkeypatch):
    _, out = folder
    make_old(out)
    directory = run_dir(out, "told", 0)
    real = Path.read_bytes

    def renamed_just_before(path):  # the migration renames between the reader's tries
        if path.name in OLD_NAMES.values() and path.exists():
            os.replace(
                path, path.with_name(next(k for k, v in OLD_NAMES.items() if v == path.name))
            )
        return real(path)

    monkeypatch.setattr(Path, "read_bytes", renamed_just_before)
    path, raw = read_sidecar(directory, RUN_META)
    assert path == directory / RUN_META and raw.startswith(b"{")
    assert not (directory / "run.json").exists()


def test_a_record_under_both_names_is_refused_by_migrate_and_read_under_the_new(folder):
    _, out = folder
    directory = run_dir(out, "given", 1)
    (directory / "run.json").write_text('{"config": {}, "status": "stale"}')
    assert len(scan(out).runs) == 4  # the reader takes _run.json
    twin = run_dir(out, "given", 0)
    shutil.copy(twin / RUN_META, twin / "run.json")  # the same bytes twice: the old goes
    done = migrate(out)
    assert done.refused == [
        (
            str(directory),
            "holds both run.json and _run.json (the reader reads _run.json); move out the "
            "stale one, or rerun the run with overwrite=true",
        )
    ]
    assert done.renamed == [str(twin)] and not (twin / "run.json").exists()
    assert (directory / "run.json").read_text().endswith('"stale"}')  # left as it was
    assert done.strays == []  # the refused folder's file is named there, not twice
    result = shepherd_migrate(out)
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert f"refused {directory}: holds both run.json and _run.json" in result.stderr


def test_stray_files_are_named_by_the_reader_and_by_migrate(folder):
    _, out = folder
    notes, copy = out / "runs/notes.txt", run_dir(out, "told", 1) / "steps (1).parquet"
    notes.write_text("what I ran")
    shutil.copy(run_dir(out, "told", 1) / "steps.parquet", copy)  # would double told's rows
    (out / "runs/_mine.txt").write_text("named with _: readers skip it")
    with pytest.raises(Exception, match="notes.txt"):
        pd.read_parquet(out / "runs")
    with pytest.warns(UserWarning, match=r"2 file\(s\) under .* stop other tools") as caught:
        frame = read_results(out)
    assert len(frame) == 4 * 300  # shepherd's own reader reads the runs alone
    assert str(notes) in str(caught[0].message) and str(copy) in str(caught[0].message)
    assert [p for p, _ in frame.attrs["strays"]] == [str(notes), str(copy)]
    result = shepherd_migrate(out)
    assert result.returncode == 0, result.stderr
    assert f"shepherd-migrate: warning: {notes}: not a run's steps file" in result.stderr
    assert notes.exists() and copy.exists()  # the user's files: named, never moved


def test_a_run_redone_in_an_old_folder_keeps_one_record(folder):
    cfg, out = folder
    make_old(out)
    directory = run_dir(out, "told", 0)
    (directory / "steps.parquet").write_bytes(b"junk")  # damaged: the sweep redoes it
    outcome = run_sweep(cfg, out, echo=quiet)
    assert outcome.finished == ["agent=told/seed=0"]
    assert sorted(p.name for p in directory.iterdir()) == [
        "_events.parquet",
        "_run.json",
        "steps.parquet",
    ]


def test_migrate_waits_for_no_one(folder):
    _, out = folder
    make_old(out)
    with folder_lock(out, "a sweep"):  # a lock of this process: the command in its own
        result = shepherd("migrate", out, cwd=out.parent)
    assert result.returncode == 2 and "is in use by a sweep" in result.stderr
    assert len(list(out.glob("runs/*/*/run.json"))) == 4  # nothing renamed


def test_the_docs_one_liners_run(sweep, tmp_path, monkeypatch):
    pytest.importorskip("duckdb")
    pytest.importorskip("polars")
    page = (ROOT / "docs" / "store.md").read_text()
    section = page.split("## Reading the results elsewhere\n")[1]
    code = section.split("```python\n")[1].split("```")[0]
    _, out = sweep
    (tmp_path / "outputs").mkdir()
    (tmp_path / "outputs/quick").symlink_to(out)
    monkeypatch.chdir(tmp_path)
    scope: dict = {}
    exec(compile(code, "docs/store.md", "exec"), scope)
    ours = tidy(read_results(out))
    for name in ("by_pandas", "by_arrow", "by_duckdb", "by_polars"):
        frame = scope[name]
        frame = frame if isinstance(frame, pd.DataFrame) else frame.to_pandas()
        pd.testing.assert_frame_equal(tidy(frame), ours, obj=name)


def runs_named(tmp_path: Path, names) -> Path:
    """A bare runs/ folder: one two-step steps file per composition name, seed 0."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    runs = tmp_path / "runs"
    for name in names:
        directory = runs / f"agent={name}" / "seed=0"
        directory.mkdir(parents=True)
        pq.write_table(
            pa.table({"step": pa.array([0, 1], pa.int64())}), directory / "steps.parquet"
        )
    return runs


def agents_read(reader, runs: Path) -> list | str:
    """The agent values `reader` reads from `runs`, or the error it raises."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            return sorted(reader(runs)["agent"].unique().tolist(), key=repr)
        except Exception as err:  # e.g. pandas: "Categorical categories must be unique"
            return f"{type(err).__name__}: {err}"


#: names the rule lets through, alone or together, that a reader might mistake for values
READ_BACK = [["N7"], ["a7", "a007"], ["e5"], ["T"], ["nan5", "Infinity5"], ["x2024-01-01"], ["n.5"]]
#: names refused as compositions, with what some reader makes of them (measured)
CODED = [["7", "007"], ["0x10"], ["1.5", "2"], ["2024-01-01"], ["true", "False"]]
CODED += [["NaN"], ["Infinity"], ["epoch"], ["1e5"]]


@pytest.mark.parametrize("names", READ_BACK, ids="+".join)
@pytest.mark.parametrize("reader", READERS, ids=lambda r: r.__name__)
def test_every_allowed_name_reads_back_as_itself_by_every_reader(tmp_path, reader, names):
    from shepherd.checks import composition_name

    assert all(composition_name("n", n) == n for n in names)
    assert agents_read(reader, runs_named(tmp_path, names)) == sorted(names, key=repr)


@pytest.mark.parametrize("names", CODED, ids="+".join)
def test_names_a_reader_turns_into_values_are_refused_as_compositions(tmp_path, names):
    from shepherd.checks import reads_back
    from shepherd.harness.checks import ConfigError, check

    runs = runs_named(tmp_path, names)
    coerced = [r.__name__ for r in READERS if agents_read(r, runs) != sorted(names)]
    assert coerced, "no reader mistakes these names: the rule refuses them for nothing"
    assert not any(reads_back(n) for n in names)
    cfg = config("experiment=single")
    cfg["agent"]["name"] = names[0]
    with pytest.raises(ConfigError, match=r"^agent\.name: a composition name must start with a"):
        check(cfg)


def test_a_stored_run_whose_name_a_reader_turns_into_a_value_is_named(tmp_path):
    runs = runs_named(tmp_path, ["7", "007"])
    assert {Path(p).parent.parent.name for p, _ in scan(runs.parent).strays} == {
        "agent=7",
        "agent=007",
    }
