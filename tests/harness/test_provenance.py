"""Provenance: the invocation and environment a sweep records, and experiment.json's keys."""

import json
import os
import subprocess
import sys
from datetime import datetime

import pytest
from helpers import config, quiet

from shepherd.harness import provenance
from shepherd.harness.plan import experiment_identity
from shepherd.harness.store import run_dir
from shepherd.harness.sweep import run_sweep


def test_invocation_outside_hydra_records_the_process():
    found = provenance.invocation()
    assert found["argv"] == sys.argv and found["overrides"] is None
    assert found["cwd"] == os.getcwd() and found["cores"] == os.cpu_count()
    assert found["usable_cores"] == len(os.sched_getaffinity(0))
    assert datetime.fromisoformat(found["started"]).utcoffset().total_seconds() == 0
    assert "job" not in found and "choices" not in found


def git(where, *args):
    subprocess.run(["git", *args], cwd=where, check=True, capture_output=True)


def test_git_state_is_the_commit_and_whether_tracked_files_changed(tmp_path):
    assert provenance.git_state(tmp_path) == (None, None)  # not a checkout: an installed wheel
    git(tmp_path, "init", "-q")
    (tmp_path / "a.py").write_text("x = 1\n")
    git(tmp_path, "add", "a.py")
    git(tmp_path, "-c", "user.email=t@t", "-c", "user.name=t", "commit", "-qm", "one")
    head = subprocess.run(
        ["git", "rev-parse", "HEAD"], cwd=tmp_path, capture_output=True, text=True
    ).stdout.strip()
    assert provenance.git_state(tmp_path) == (head, False)
    (tmp_path / "a.py").write_text("x = 2\n")
    assert provenance.git_state(tmp_path) == (head, True)


def test_environment_names_the_packages_without_importing_torch():
    code = (
        "import sys, json; from shepherd.harness.provenance import environment; "
        "e = environment(); print(json.dumps([e, 'torch' in sys.modules]))"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    found, torch_imported = json.loads(done.stdout)
    assert not torch_imported
    for key in ("shepherd", "python", "numpy", "pyarrow", "pandas", "hydra-core", "gymnasium"):
        assert found[key], key
    assert {"git_commit", "git_dirty"} <= set(found)
    for name in provenance.OPTIONAL:  # present exactly when installed
        assert (name in found) == (provenance._version(name) is not None)


@pytest.fixture
def tiny():
    return config("experiment=single", "steps=300", "seeds=2", "workers=1", "report=false")


def test_run_sweep_writes_the_invocation_and_keeps_the_other_keys(tiny, tmp_path):
    run_sweep(tiny, tmp_path, echo=quiet)
    record = json.loads((tmp_path / "experiment.json").read_text())
    assert set(record) == {"identity", "seeds", "config", "invocation"}
    assert record["identity"] == experiment_identity(tiny) and record["config"] == tiny
    invocation = record["invocation"]
    assert invocation["argv"] == sys.argv and invocation["wall_seconds"] > 0
    meta = json.loads((run_dir(tmp_path, "N7", 0) / "_run.json").read_text())
    assert meta["versions"] == provenance.environment()
    # a rerun with nothing left to run keeps the invocation that ran the runs
    run_sweep(tiny, tmp_path, echo=quiet)
    again = json.loads((tmp_path / "experiment.json").read_text())
    assert again["invocation"] == invocation and again["identity"] == record["identity"]
