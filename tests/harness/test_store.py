"""The store's pieces on their own: safe run folders, verification, the folder lock."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest

from shepherd.harness.lock import FolderBusy, folder_lock
from shepherd.harness.store import (
    StoreError,
    Unfinished,
    parse_run_folder,
    read_results,
    run_dir,
    scan,
    seed_list,
    steps_table,
    verify_run,
    write_run,
)


def a_run(out, agent="N7", seed=0, steps=100):
    table = steps_table(np.ones(steps), np.ones(steps), np.zeros(steps), np.zeros(steps, bool))
    return write_run(
        out,
        agent,
        seed,
        table,
        {"config": {"agent": {"kind": "random"}, "steps": steps}, "hash": "h"},
    )


@pytest.mark.parametrize(
    "name", ["../../../x", "a/b", ".hidden", "-flag", "a=b", "", "x" * 101, "<script>", "tab\there"]
)
def test_unsafe_names_never_make_a_folder(tmp_path, name):
    with pytest.raises(StoreError, match=r"composition name must match .* \(letters, digits"):
        run_dir(tmp_path, name, 0)
    assert list(tmp_path.iterdir()) == []


def test_a_run_folder_must_resolve_inside_runs(tmp_path):
    outside = tmp_path / "elsewhere"
    outside.mkdir()
    (tmp_path / "out" / "runs").mkdir(parents=True)
    (tmp_path / "out" / "runs" / "agent=N7").symlink_to(outside)
    with pytest.raises(StoreError, match="resolves outside"):
        a_run(tmp_path / "out")
    assert list(outside.iterdir()) == []


def test_run_json_records_the_steps_file_and_verify_checks_it(tmp_path):
    directory = a_run(tmp_path, steps=100)
    meta = verify_run(directory, "N7", 0, steps=100)
    assert meta["steps_rows"] == 100 and len(meta["steps_sha256"]) == 64
    with pytest.raises(StoreError, match="100 rows where the experiment's runs have 99"):
        verify_run(directory, "N7", 0, steps=99)
    with pytest.raises(
        StoreError, match="a run of agent=N7 seed=0 in the folder of agent=N7 seed=1"
    ):
        verify_run(directory, "N7", 1)
    (directory / "_run.json").write_text(json.dumps({**meta, "status": "running"}))
    with pytest.raises(Unfinished):
        verify_run(directory, "N7", 0)


@pytest.mark.parametrize(
    "folder,parsed",
    [
        ("agent=N7/seed=3", ("N7", 3)),
        ("agent=N7/seed=03", None),
        ("agent=N7/seed=-1", None),
        ("agent=N7/seed=x", None),
        ("agent=../seed=1", None),
        ("N7/seed=1", None),
    ],
)
def test_run_folder_names(tmp_path, folder, parsed):
    assert parse_run_folder(tmp_path / "runs" / folder) == parsed


def test_a_misnamed_folder_is_left_out_by_name(tmp_path):
    a_run(tmp_path, seed=3)
    os.rename(run_dir(tmp_path, "N7", 3), tmp_path / "runs" / "agent=N7" / "seed=03")
    found = scan(tmp_path)
    assert found.runs == [] and "not a run folder" in found.left_out[0][1]
    with pytest.raises(StoreError, match="no finished runs.*not a run folder"):
        read_results(tmp_path)


def test_seed_list():
    assert seed_list([5, 0, 1, 2, 7, 8]) == "0-2, 5, 7-8"


def test_the_lock_is_exclusive_across_processes_and_reentrant_within_one(tmp_path):
    holder = (
        "import sys, time; from shepherd.harness.lock import folder_lock\n"
        "with folder_lock(sys.argv[1], 'test-holder'):\n"
        "    print('held', flush=True); time.sleep(60)"
    )
    proc = subprocess.Popen(
        [sys.executable, "-c", holder, str(tmp_path)], stdout=subprocess.PIPE, text=True
    )
    try:
        assert proc.stdout.readline() == "held\n"
        with pytest.raises(FolderBusy, match=rf"in use by test-holder \(pid {proc.pid} on host "):
            with folder_lock(tmp_path, "me"):
                pass
    finally:
        proc.kill()
        proc.wait()
    with folder_lock(tmp_path, "me"):  # the dead holder's lock went with it
        with folder_lock(tmp_path, "me again"):  # re-entrant in one process
            pass
