"""backend=ray on a real two-node Ray cluster (`ray start`, as on two machines, here on
one): both nodes run batches, the bytes are the local backend's, and a node killed while it
runs a batch costs only that batch, which is sent again to the other node."""

import os
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import pytest

ray = pytest.importorskip("ray")

import shepherd.cli.run  # noqa: E402, F401  (registers the schemas)
from helpers import files_of, shepherd_start  # noqa: E402

from shepherd.harness.store import TEMP_MARK, scan  # noqa: E402
from shepherd.harness.sweep import (  # noqa: E402
    RAY_RETRIES,
    SHARED_MARK,
    _ray_batch,
    _ray_results,
)

SEEDS, STEPS = 6, 8000  # batch_size=1: six batches of a few seconds each
SWEEP = ["experiment=single", f"seeds={SEEDS}", f"steps={STEPS}", "batch_size=1", "report=false"]
SECOND_IP = "127.0.0.2"  # the second node's own address (all of 127/8 is loopback)


def free_ports(count: int) -> list[int]:
    """Ports free now, all different: the cluster's own, so that it cannot collide with
    another Ray on the machine (a parallel test's ray.init)."""
    sockets = [socket.socket() for _ in range(count)]
    try:
        for s in sockets:
            s.bind(("", 0))
        return [s.getsockname()[1] for s in sockets]
    finally:
        for s in sockets:
            s.close()


def processes() -> dict[int, tuple[int, str]]:
    """pid -> (parent pid, command line) of every process (Linux /proc)."""
    table = {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                stat = (entry / "stat").read_text()
                cmdline = (entry / "cmdline").read_bytes().replace(b"\0", b" ").decode()
            except OSError:  # gone meanwhile
                continue
            table[int(entry.name)] = (int(stat.rsplit(")", 1)[1].split()[1]), cmdline)
    return table


def tree(roots: set[int], table: dict) -> set[int]:
    """`roots` and all their descendants."""
    found, grew = set(roots), True
    while grew:
        more = {pid for pid, (parent, _) in table.items() if parent in found} - found
        found |= more
        grew = bool(more)
    return found


def kill(pids: set[int]) -> None:
    for pid in pids:
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass


def ray_start(temp: str, *args) -> None:
    # this interpreter's `ray`, so the workers import this checkout of shepherd
    command = [sys.executable, "-m", "ray.scripts.scripts", "start", f"--temp-dir={temp}"]
    command += ["--disable-usage-stats", "--include-log-monitor=false", "--num-cpus=1"]
    command += ["--object-store-memory=80000000", *args]
    done = subprocess.run(command, capture_output=True, text=True, timeout=120, env=ENV)
    assert done.returncode == 0, done.stdout + done.stderr


ENV = {
    **os.environ,
    "RAY_USAGE_STATS_ENABLED": "0",
    # Ray 2.61 and later refuse to start a cluster without a token (token authentication
    # is on for every cluster): one for this cluster, given to its nodes and the driver
    # alike, as on real machines; older Rays ignore both
    "RAY_AUTH_MODE": "token",
    "RAY_AUTH_TOKEN": secrets.token_hex(32),
    "SDL_VIDEODRIVER": "dummy",
    # a dead node is declared dead in a few seconds, not Ray's default half a minute; not
    # faster, or a live node whose raylet is slow to answer on loaded cores (CI runs two
    # test workers on two cores) is declared dead too
    "RAY_health_check_initial_delay_ms": "0",
    "RAY_health_check_period_ms": "500",
    "RAY_health_check_timeout_ms": "1500",
    "RAY_health_check_failure_threshold": "4",
}


def node_args(ports: list[int]) -> list[str]:
    """One node's ports, all named: two nodes on one machine must not share any."""
    keys = ("node-manager", "object-manager", "dashboard-agent-listen", "dashboard-agent-grpc")
    keys += ("metrics-export", "runtime-env-agent")
    args = [f"--{key}-port={port}" for key, port in zip(keys, ports)]
    return args + ["--worker-port-list=" + ",".join(map(str, ports[len(keys) :]))]


@dataclass
class Cluster:
    address: str  # the head's
    head: str  # node ids
    second: str
    head_raylet: int  # pids; a raylet's process tree is its node
    second_raylet: int


def raylet(ports: list[int]) -> tuple[int, str]:
    """(pid, node id) of the raylet that listens on ports[0], its node manager port."""
    for pid, (_, cmd) in processes().items():
        if "raylet/raylet " in cmd and f"--node_manager_port={ports[0]} " in cmd + " ":
            return pid, cmd.split("--node_id=")[1].split()[0]
    raise AssertionError(f"no raylet with node manager port {ports[0]}")


@pytest.fixture
def cluster():
    """A head node and a second node that joins it, each with one CPU; stopped (by pid:
    `ray stop` would stop every Ray on the machine) however the test ends."""
    # short: Ray's socket paths live under it and a Unix socket path has ~100 characters
    temp = tempfile.mkdtemp(prefix="rayc", dir="/tmp")
    ports = free_ports(22)
    head, second = ports[2:12], ports[12:22]
    try:
        ray_start(
            temp,
            "--head",
            f"--port={ports[0]}",
            f"--dashboard-port={ports[1]}",
            "--include-dashboard=false",
            *node_args(head),
        )
        ray_start(
            temp,
            f"--address=127.0.0.1:{ports[0]}",
            f"--node-ip-address={SECOND_IP}",
            *node_args(second),
        )
        (head_pid, head_node), (second_pid, second_node) = raylet(head), raylet(second)
        yield Cluster(f"127.0.0.1:{ports[0]}", head_node, second_node, head_pid, second_pid)
    finally:
        table = processes()
        kill(tree({pid for pid, (_, cmd) in table.items() if temp in cmd}, table))
        shutil.rmtree(temp, ignore_errors=True)


def shepherd_run(out: Path, *args) -> subprocess.Popen:
    return shepherd_start(*SWEEP, f"out={out}", *args, cwd=out.parent, env=ENV)


def workers(out: Path) -> dict[str, dict]:
    """run name -> _run.json's `worker`, for the finished runs in `out`."""
    return {f"agent={r.agent}/seed={r.seed}": r.meta["worker"] for r in scan(out).runs}


def busy_worker(raylet_pid: int) -> int | None:
    """A worker of that raylet running a batch (Ray titles it with the task's name)."""
    for pid, (parent, cmd) in processes().items():
        if parent == raylet_pid and cmd.startswith("ray::_ray_batch"):
            return pid
    return None


def wait_until(condition, sweep: subprocess.Popen, what: str, polls: int = 1) -> None:
    """Until `condition()` holds at `polls` polls in a row, 0.2 s apart (a generous limit:
    on two cores shared with the other tests a batch takes many times its idle time)."""
    deadline, held = time.time() + 240, 0
    while held < polls:
        held = held + 1 if condition() else 0
        assert sweep.poll() is None, f"the sweep ended before {what}"
        assert time.time() < deadline, f"no {what} in 240 s"
        time.sleep(0.2)


def stopped(*processes) -> None:
    for process in processes:
        process.kill()
        process.wait()


@pytest.mark.slow
def test_a_node_killed_mid_sweep_costs_only_its_batch_and_ctrl_c_cancels(cluster, tmp_path):
    local = shepherd_run(tmp_path / "local", "workers=1")
    sweep = shepherd_run(tmp_path / "ray", "backend=ray", f"ray.address={cluster.address}")
    try:
        # the second node dies in its second batch: its first is done and stays done
        wait_until(
            lambda: (
                cluster.second in [w["ray_node"] for w in workers(tmp_path / "ray").values()]
                and busy_worker(cluster.second_raylet)
            ),
            sweep,
            "a second batch on the second node",
            polls=2,  # not the first batch's last instant, after its run was written
        )
        table = processes()
        kill(tree({cluster.second_raylet}, table))
        _, stderr = sweep.communicate(timeout=300)
        local.communicate(timeout=300)
    finally:
        stopped(local, sweep)
    assert sweep.returncode == 0 and local.returncode == 0, stderr
    lost = [line for line in stderr.splitlines() if "worker or node was lost" in line]
    # one batch lost, said in one line naming its run (a second if the resend went to the
    # dead node before the cluster knew it was dead)
    resent = {line.split("sending ")[1].split(" again")[0] for line in lost}
    assert len(resent) == 1 and 1 <= len(lost) <= RAY_RETRIES, stderr
    resent = resent.pop()
    ran = workers(tmp_path / "ray")
    assert len(ran) == SEEDS and ran[resent]["ray_node"] == cluster.head
    assert {w["ray_node"] for w in ran.values()} == {cluster.head, cluster.second}
    assert files_of(tmp_path / "ray") == files_of(tmp_path / "local") != {}
    assert not list((tmp_path / "ray").glob(f"**/.*{TEMP_MARK}*"))  # nor the shared mark
    here = {(w["host"], w["ray_node"]) for w in workers(tmp_path / "local").values()}
    assert here == {(socket.gethostname(), None)}

    # Ctrl-C on the head alone: the sweep stops, the batch it runs is not left running
    stop = shepherd_run(tmp_path / "stop", "backend=ray", f"ray.address={cluster.address}")
    try:
        wait_until(lambda: busy_worker(cluster.head_raylet), stop, "a batch on the head")
        stop.send_signal(signal.SIGINT)
        _, stderr = stop.communicate(timeout=60)
    finally:
        stopped(stop)
    assert stop.returncode == 130 and "rerun the same command to resume" in stderr, stderr
    deadline = time.time() + 10
    while busy_worker(cluster.head_raylet) and time.time() < deadline:
        time.sleep(0.1)
    assert busy_worker(cluster.head_raylet) is None
    found = scan(tmp_path / "stop")
    assert len(found.runs) < SEEDS and not found.damaged


def test_a_worker_that_cannot_see_the_results_folder_writes_nothing(tmp_path):
    batch = {"spec": {"name": "N7"}, "seeds": [3, 4]}
    result = _ray_batch((batch, str(tmp_path), {}), f"{SHARED_MARK}absent")
    assert not result["ok"] and result["runs"] == ["agent=N7/seed=3", "agent=N7/seed=4"]
    assert f"out={tmp_path} is not this sweep's results folder" in result["error"]
    assert "shares" in result["error"] and list(tmp_path.iterdir()) == []


class FakeRay:
    """The Ray calls _ray_results makes; the batch of seed s is lost (NodeDiedError) the
    first losses[s] times it is sent, then done."""

    exceptions = ray.exceptions

    def __init__(self, losses: dict[int, int]):
        self.losses, self.sent, self.cancelled = dict(losses), [], []

    def remote(self, function):
        return self

    def options(self, **options):
        assert options == {"max_retries": 0}  # resent by the driver, not by Ray
        return Task(self)

    def wait(self, refs, num_returns, timeout):
        return refs[:num_returns], refs[num_returns:]

    def get(self, ref):
        seed = ref[1]
        if self.losses.get(seed, 0) > 0:
            self.losses[seed] -= 1
            raise self.exceptions.NodeDiedError("node a1b2 died")
        return {"ok": True, "runs": [f"agent=N7/seed={seed}"]}

    def cancel(self, ref, force):
        self.cancelled.append(ref[1])


class Task:
    def __init__(self, fake: FakeRay):
        self.fake = fake

    def remote(self, task, mark):
        """A ref naming the batch's seed."""
        self.fake.sent.append(task[0]["seeds"][0])
        return object(), task[0]["seeds"][0]


BATCHES = [{"spec": {"name": "N7"}, "seeds": [s], "steps": 10} for s in (0, 1, 2)]


def test_a_lost_batch_is_sent_again_then_reported_by_name():
    lines = []
    fake = FakeRay({1: 1, 2: RAY_RETRIES + 1})  # seed 1's batch lost once, seed 2's always
    results = _ray_results(fake, BATCHES, ("/out", {}, "mark"), lambda t, file: lines.append(t))
    by_seed = {batch["seeds"][0]: result for batch, result in results}
    assert by_seed[0]["ok"] and by_seed[1]["ok"] and not by_seed[2]["ok"]
    assert by_seed[2]["runs"] == ["agent=N7/seed=2"]
    lost = "its worker or node was lost (NodeDiedError)"
    assert by_seed[2]["error"] == f"{lost}, sent {RAY_RETRIES + 1} times"
    assert sorted(fake.sent) == [0, 1, 1] + [2] * (RAY_RETRIES + 1)
    assert lines[0] == f"{lost}: sending agent=N7/seed=1 again (1 of {RAY_RETRIES})"
    assert len(lines) == 1 + RAY_RETRIES and fake.cancelled == []


def test_closing_the_results_cancels_what_still_runs():
    fake = FakeRay({})
    results = _ray_results(fake, BATCHES, ("/out", {}, "mark"), print)
    next(results)  # then Ctrl-C, say
    results.close()
    assert fake.cancelled == [1, 2]


class PruningRay(FakeRay):
    """A Ray on which seed 0's batch comes back pruned (trial_watch.py); each task's trial
    spec is kept."""

    def __init__(self):
        super().__init__({})
        self.trials = []

    def is_initialized(self):
        return True  # as a caller's own ray.init: run_ray joins it

    def options(self, **options):
        fake = self

        class Kept(Task):
            def remote(self, task, mark):
                fake.trials.append(task[4])
                return super().remote(task, mark)

        return Kept(self)

    def get(self, ref):
        if ref[1] == 0:
            why = "pruned at step 5 (value so far 0)"
            return {"ok": False, "runs": ["agent=N7/seed=0"], "error": why, "pruned": why}
        return super().get(ref)


def test_a_pruned_batch_on_ray_stops_the_sweep_and_cancels_the_rest(tmp_path, monkeypatch):
    from shepherd.harness.pool import Interrupted
    from shepherd.harness.sweep import Outcome
    from shepherd.harness.sweep_ray import run_ray

    fake = PruningRay()
    monkeypatch.setitem(sys.modules, "ray", fake)  # run_ray's `import ray`
    outcome, trial = Outcome(), {"seed": 0, "every": 5}
    cfg = {"ray": {"address": None}, "progress_every": 0}
    with pytest.raises(Interrupted):
        run_ray(cfg, BATCHES, tmp_path, {}, outcome, None, trial)
    assert outcome.pruned == "pruned at step 5 (value so far 0)" and not outcome.failed
    assert fake.trials == [trial] * 3  # every batch took the trial's spec
    assert fake.cancelled == [1, 2]  # the other batches, still running, are cancelled
    assert not list(tmp_path.iterdir())  # nor is the shared mark left behind
