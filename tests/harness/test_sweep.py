"""The results store's guarantees, through `shepherd-run` and `shepherd-report` (their
refusals in this process, their runs, stops and kills in subprocesses): one config per name,
one sweep per folder, verified finished runs, clean stops."""

import gc
import json
import os
import shutil
import signal
import subprocess
import time
from pathlib import Path

import pytest

from shepherd.agents.base import Agent
from shepherd.harness.plan import plan
from shepherd.harness.store import StoreError, read_results, run_dir
from shepherd.harness.sweep import execute_batch
from tests.helpers import in_process, quiet, refused, shepherd, shepherd_start, small

#: one worker runs this module, so its module-scoped fixture is built once
pytestmark = pytest.mark.xdist_group("test_sweep")

SMALL = ("experiment=single", "steps=3000", "workers=1", "report=false")
STEPS = 4000  # about a second a run: signals land with runs left to do
LONG = ("experiment=single", "seeds=8", f"steps={STEPS}", "batch_size=1")
#: a sweep that holds its folder (about 30 s) while a second command is refused and a
#: report tried, on a machine some times faster than this one too
HOLDER = ("experiment=single", "seeds=8", "steps=10000", "batch_size=1")


def wait_for(condition, timeout=180.0):
    deadline = time.time() + timeout
    while time.time() < deadline:
        if condition():
            return True
        time.sleep(0.05)
    raise AssertionError("timed out")


def done_runs(out: Path) -> int:
    return len(list(out.glob("runs/*/*/_run.json")))


def workers_of(pid: int) -> list[int]:
    """The pool's worker processes of `pid` (from /proc: the resource tracker excluded)."""
    found = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            ppid = int((entry / "stat").read_text().rsplit(")", 1)[1].split()[1])
            cmdline = (entry / "cmdline").read_bytes()
        except (OSError, IndexError, ValueError):
            continue
        if ppid == pid and b"spawn_main" in cmdline:
            found.append(int(entry.name))
    return found


def alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


@pytest.fixture(scope="module")
def finished(tmp_path_factory) -> Path:
    """A finished sweep with its report: N7 seeds 0-3, alpha 0.2 (built once, copied)."""
    out = tmp_path_factory.mktemp("finished") / "x"
    result = shepherd("run", *SMALL, "seeds=4", "report=true", f"out={out}", cwd=out.parent)
    assert result.returncode == 0, result.stderr
    return out


@pytest.fixture
def folder(finished, tmp_path) -> Path:
    """A copy of `finished` of this test's own."""
    return Path(shutil.copytree(finished, tmp_path / "x"))


def stored_alphas(out: Path) -> dict[int, float]:
    return {
        int(p.parent.name[5:]): json.loads(p.read_text())["config"]["agent"]["alpha"]
        for p in out.glob("runs/agent=N7/*/_run.json")
    }


# ------------------------------------------------------------ one config per name
@pytest.mark.slow
def test_a_second_config_under_one_name_is_refused_and_nothing_moves(folder, tmp_path):
    before = {p: p.read_bytes() for p in folder.glob("runs/*/*/*")}
    other = refused(
        *SMALL, "seeds=3", "first_seed=4", "agent.alpha=0.9", f"out={folder}", cwd=tmp_path
    )
    assert "agent=N7 holds 4 run(s) of another config (seeds 0-3; agent.alpha: 0.2 vs 0.9" in other
    assert {p: p.read_bytes() for p in folder.glob("runs/*/*/*")} == before


@pytest.mark.slow
def test_overwrite_removes_every_run_of_the_old_config_under_that_name(folder, tmp_path):
    result = shepherd(
        "run", *SMALL, "seeds=3", "agent.alpha=0.9", "overwrite=true", f"out={folder}", cwd=tmp_path
    )
    assert result.returncode == 0, result.stderr
    assert stored_alphas(folder) == {0: 0.9, 1: 0.9, 2: 0.9}  # seed 3 of 0.2 is gone
    assert "N7         3" in result.stdout  # the summary: 3 seeds, one config


@pytest.mark.slow
def test_readers_refuse_a_folder_that_pools_two_configs(folder, tmp_path):
    meta = run_dir(folder, "N7", 2) / "_run.json"  # a run of alpha 0.9 pooled in by hand
    data = json.loads(meta.read_text())
    data["config"]["agent"]["alpha"] = 0.9
    meta.write_text(json.dumps(data))
    with pytest.raises(
        StoreError,
        match=r"agent=N7 holds runs of 2 configs under one name "
        r"\(seeds 0-1, 3 vs 2 differ in agent.alpha: 0.2 vs 0.9",
    ):
        read_results(folder)
    report = in_process("report", folder, cwd=tmp_path)
    assert report.returncode == 2 and "agent.alpha: 0.2 vs 0.9" in report.stderr
    # planning checks every run of the name, not only the seeds asked for
    again = refused(*SMALL, "seeds=1", f"out={folder}", cwd=tmp_path)
    assert "seeds 2; agent.alpha: 0.9 vs 0.2" in again


@pytest.mark.slow
def test_the_summary_and_the_report_leave_out_the_same_runs(folder, tmp_path):
    (run_dir(folder, "N7", 1) / "steps.parquet").write_bytes(b"junk")
    frame = read_results(folder)
    assert sorted(frame.seed.unique()) == [0, 2, 3]
    assert [p for p, _ in frame.attrs["left_out"]] == [str(run_dir(folder, "N7", 1))]
    report = in_process("report", folder, "--resamples", 50, cwd=tmp_path)
    assert report.returncode == 0, report.stderr
    assert "N7,3," in (folder / "report" / "summary.csv").read_text()  # composition, seeds
    md = (folder / "report" / "report.md").read_text()
    assert "seed=1`: steps.parquet: its sha256 is not" in md


# ------------------------------------------------------------ one sweep per folder
@pytest.mark.parametrize("second", [("agent.alpha=0.9",), ()])
@pytest.mark.slow
def test_a_second_sweep_on_a_busy_folder_is_refused_at_once(tmp_path, second):
    out = tmp_path / "x"
    first = shepherd_start(*HOLDER, "workers=1", f"out={out}", cwd=tmp_path)
    try:
        wait_for(lambda: (out / ".lock").exists() and b"pid" in (out / ".lock").read_bytes())
        began = time.time()
        other = refused(*HOLDER, "workers=1", *second, f"out={out}", cwd=tmp_path)
        assert time.time() - began < 30  # refused at once, not after waiting
        assert f"{out} is in use by shepherd-run (pid {first.pid} on host " in other
        report = in_process("report", out, cwd=tmp_path)
        assert report.returncode == 2 and f"pid {first.pid}" in report.stderr
    finally:
        first.send_signal(signal.SIGKILL)
        first.wait()
    # the killed holder's lock dies with it: the next sweep runs
    rerun = shepherd("run", *HOLDER, "seeds=1", "workers=1", f"out={out}", cwd=tmp_path)
    assert rerun.returncode == 0, rerun.stderr


# ------------------------------------------------------------ finished means verified
@pytest.mark.slow
def test_damaged_and_copied_runs_are_named_and_redone(finished, folder, tmp_path):
    out = folder
    steps = [run_dir(out, "N7", s) / "steps.parquet" for s in range(4)]
    steps[0].write_bytes(steps[0].read_bytes()[:-100])  # truncated
    steps[1].write_bytes(steps[2].read_bytes())  # swapped
    (run_dir(out, "N7", 3) / "_run.json").write_text("{not json")
    shutil.copytree(run_dir(out, "N7", 2), run_dir(out, "N7", 5))  # copied beside
    (run_dir(out, "N7", 2) / ".steps.parquet.tmp-4242").write_bytes(b"a killed writer's")
    frame = read_results(out, ["step"])
    assert sorted(frame.seed.unique()) == [2]  # seed 5's copy says seed 2: not counted twice
    rerun = shepherd("run", *SMALL, "seeds=4", f"out={out}", cwd=tmp_path)
    assert rerun.returncode == 0, rerun.stderr
    assert "3 run(s) finished, 1 already done" in rerun.stdout
    for seed, why in [
        (0, "sha256 is not the one"),
        (1, "sha256 is not the one"),
        (3, "_run.json: not a JSON file"),
    ]:
        assert f"redoing {run_dir(out, 'N7', seed)}: " in rerun.stderr
        assert why in rerun.stderr.split(f"seed={seed}: ", 1)[1].splitlines()[0]
    assert "removed 1 temp file(s) left by a killed writer" in rerun.stderr
    for seed in range(4):
        assert (run_dir(out, "N7", seed) / "steps.parquet").read_bytes() == (
            run_dir(finished, "N7", seed) / "steps.parquet"
        ).read_bytes()
    assert not list(out.glob("runs/*/*/.*tmp*"))
    frame = read_results(out, ["step"])
    assert sorted(frame.seed.unique()) == [0, 1, 2, 3]
    assert "agent=N7/seed=5" in frame.attrs["left_out"][0][0]
    assert (
        "a run of agent=N7 seed=2 in the folder of agent=N7 seed=5" in frame.attrs["left_out"][0][1]
    )


@pytest.mark.parametrize("content", ['{"config": [1, 2], "identity": {}}', "[]", "{broken"])
@pytest.mark.slow
def test_a_damaged_experiment_json_is_named_and_nothing_is_lost(folder, tmp_path, content):
    out = folder
    (out / "experiment.json").write_text(content)
    runs = {p: p.read_bytes() for p in out.glob("runs/*/*/*")}
    assert f"{out}/experiment.json is damaged" in refused(
        *SMALL, "seeds=2", f"out={out}", cwd=tmp_path
    )
    report = in_process("report", out, cwd=tmp_path)
    assert report.returncode == 2 and f"{out}/experiment.json is damaged" in report.stderr
    assert {p: p.read_bytes() for p in out.glob("runs/*/*/*")} == runs
    if content == "[]":  # overwrite=true starts the folder afresh
        fresh = shepherd("run", *SMALL, "seeds=2", "overwrite=true", f"out={out}", cwd=tmp_path)
        assert fresh.returncode == 0, fresh.stderr
        assert sorted(read_results(out).seed.unique()) == [0, 1]


# ------------------------------------------------------------ interrupts and dying processes
@pytest.mark.parametrize("how", ["ctrl-c", "sigterm", "ctrl-c twice"])
@pytest.mark.slow
def test_an_interrupted_sweep_stops_at_once_and_counts_what_is_on_disk(tmp_path, how):
    out = tmp_path / "x"
    proc = shepherd_start(*LONG, "workers=2", f"out={out}", cwd=tmp_path)
    wait_for(lambda: done_runs(out) >= 1 and len(workers_of(proc.pid)) == 2)
    workers = workers_of(proc.pid)
    began = time.time()
    if how == "sigterm":
        proc.send_signal(signal.SIGTERM)
    else:
        os.killpg(proc.pid, signal.SIGINT)  # a terminal's Ctrl-C: the whole group
        if how == "ctrl-c twice":
            time.sleep(0.05)
            os.killpg(proc.pid, signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=60)
    assert time.time() - began < 10, stderr
    assert proc.returncode == 130, stderr
    assert "interrupted" in stderr and "Traceback" not in stderr
    wait_for(lambda: not any(alive(w) for w in workers), timeout=5)
    kept = done_runs(out)
    assert 1 <= kept < 8
    if how != "ctrl-c twice":  # the second exits without a summary
        assert f"{kept} run(s) finished" in stdout
    assert len(read_results(out, ["step"])) == kept * STEPS
    if how == "ctrl-c twice":
        return
    assert not list(out.glob("**/.*tmp*"))  # what the terminated workers were writing
    if how == "ctrl-c":
        resumed = shepherd("run", *LONG, "workers=2", f"out={out}", cwd=tmp_path)
        assert (
            resumed.returncode == 0
            and f"{8 - kept} run(s) finished, {kept} already" in resumed.stdout
        )


def test_ctrl_c_with_one_worker_stops_while_its_batch_is_stuck_in_c(tmp_path, monkeypatch):
    """With workers=1 the batch runs in this process: a numba compile (tens of seconds for
    many tilings) keeps a thread in C, where no Python signal handler runs. The stand-in
    batch blocks SIGINT on its thread for as long, and Ctrl-C must still stop the sweep."""
    import threading

    import shepherd.harness.sweep as sweep

    release, main, sent = threading.Event(), threading.main_thread().ident, []

    def ctrl_c():
        sent.append(time.time())
        signal.pthread_kill(main, signal.SIGINT)

    def stuck(task, progress=None):
        signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})  # as C code: no handler
        try:
            threading.Timer(0.3, ctrl_c).start()
            release.wait(10)
        finally:
            signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})
        return {"ok": False, "runs": [], "error": "not stopped"}

    monkeypatch.setattr(sweep, "execute_batch", stuck)
    cfg = small("experiment=single", "seeds=1")
    try:
        outcome = sweep.run_sweep(cfg, tmp_path, echo=quiet)
    finally:
        release.set()
    assert outcome.interrupted and not outcome.failed
    assert time.time() - sent[0] < 5  # the batch's thread gets GRACE_SECONDS, 2


@pytest.mark.slow
def test_workers_die_with_a_killed_sweep(tmp_path):
    out = tmp_path / "x"
    proc = shepherd_start(*LONG, "workers=2", f"out={out}", cwd=tmp_path)
    wait_for(lambda: len(workers_of(proc.pid)) == 2)
    workers = workers_of(proc.pid)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    wait_for(lambda: not any(alive(w) for w in workers), timeout=5)
    files = sorted(out.glob("runs/**/*"))
    time.sleep(3)
    assert sorted(out.glob("runs/**/*")) == files  # no orphan writes on


@pytest.mark.slow
def test_a_worker_killed_mid_sweep_fails_its_batch_and_the_sweep_goes_on(tmp_path):
    out = tmp_path / "x"
    proc = shepherd_start(*LONG, "workers=2", f"out={out}", cwd=tmp_path)
    wait_for(lambda: done_runs(out) >= 1 and len(workers_of(proc.pid)) == 2)
    victim = workers_of(proc.pid)[0]
    os.kill(victim, signal.SIGKILL)  # as the OOM killer would
    stdout, stderr = proc.communicate(timeout=300)
    assert proc.returncode == 1, stderr
    assert "Traceback" not in stderr and "BrokenProcessPool" not in stderr
    failed = [line for line in stderr.splitlines() if line.startswith("error in ")]
    assert len(failed) == 1 and "its worker process was killed by SIGKILL" in failed[0]
    assert "7 run(s) finished, 0 already done, 1 failed" in stdout
    assert "N7         7" in stdout  # the summary of what finished
    assert done_runs(out) == 7


# ------------------------------------------------------------ the report's own writes
@pytest.mark.slow
def test_a_report_that_cannot_be_written_is_one_line_and_keeps_the_old_one(folder, tmp_path):
    import resource

    before = {p.name: p.read_bytes() for p in (folder / "report").iterdir()}

    def small_files():  # a full disk: any write past 4 kB fails (EFBIG, not a signal)
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (4096, 4096))

    full = shepherd("report", folder, "--resamples", 50, cwd=tmp_path, preexec_fn=small_files)
    assert full.returncode == 2, full.stderr
    assert (
        f"shepherd-report: error: cannot write the report to {folder}/report: File too large"
        in full.stderr
        and "Traceback" not in full.stderr
    )
    assert {p.name: p.read_bytes() for p in (folder / "report").iterdir()} == before
    assert not list(folder.glob(".*tmp*"))


@pytest.mark.slow
def test_a_report_on_a_read_only_folder_is_one_line(folder, tmp_path):
    out, before = folder, {p.name: p.read_bytes() for p in (folder / "report").iterdir()}
    if os.geteuid() == 0:  # root writes through permission bits: make it immutable
        if subprocess.run(["chattr", "+i", str(out)], capture_output=True).returncode:
            pytest.skip("running as root where chattr +i is not available")
        undo = ["chattr", "-i", str(out)]
    else:
        out.chmod(0o555)
        undo = ["chmod", "755", str(out)]
    try:
        result = in_process("report", out, "--resamples", 50, cwd=tmp_path)
    finally:
        subprocess.run(undo, check=True)
    assert result.returncode == 2, result.stderr
    assert f"cannot write the report to {out}/report" in result.stderr
    assert {p.name: p.read_bytes() for p in (out / "report").iterdir()} == before


@pytest.mark.parametrize(
    "args,message",
    [
        (["steps=1000000000000"], "one run's step log of steps=1,000,000,000,000 needs 6519.3 GiB"),
        (
            ["env.width=2", "env.height=2"],
            "env.height: board width=2, height=2 (dims=2) is too small",
        ),
    ],
)
def test_what_cannot_run_is_refused_before_anything_is_written(tmp_path, args, message):
    result = refused("experiment=single", "seeds=1", *args, f"out={tmp_path / 'x'}", cwd=tmp_path)
    assert message in result
    assert list(tmp_path.iterdir()) == []


@pytest.mark.slow
def test_a_finished_batch_leaves_no_agent_behind(tmp_path):
    """A worker runs batch after batch: the last batch's agent (and its Q-values, which
    reference cycles would keep until Python's cyclic collector happens to run) must be
    gone when the next one starts, or a long sweep's workers grow until killed."""

    def agents() -> int:
        return sum(isinstance(o, Agent) for o in gc.get_objects())

    cfg = small("experiment=quick", "seeds=1", "steps=50")
    batches = plan(cfg, tmp_path).batches
    gc.collect()
    before = agents()
    gc.disable()  # only execute_batch's own collection may free the agent
    try:
        results = [execute_batch((b, tmp_path, {})) for b in batches]
        left = agents() - before
    finally:
        gc.enable()
    assert all(r["ok"] for r in results), results
    assert left == 0
