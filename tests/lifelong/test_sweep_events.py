"""Events through the harness: part of a run's identity, recorded beside its steps,
reproducible to the byte, checked before anything is written."""

import json

import pyarrow.parquet as pq
import pytest
from helpers import config, files_of, quiet, refused

from shepherd.harness.compose import compositions
from shepherd.harness.identity import run_hash
from shepherd.harness.schema import ConfigError
from shepherd.harness.store import read_results
from shepherd.harness.sweep import run_sweep

SWAP = "env.events=[{step: 600, swap: true}]"
COMPS = (
    "experiment.compositions=[{kind: shepherd, resolutions: [5], name: given},"
    " {kind: shepherd, resolutions: [5], name: learned, weights: learned},"
    " {kind: shepherd, resolutions: [5], name: told, events: [{step: 600, swap: true}]}]"
)
SMALL = ("steps=1500", "seeds=2", "workers=1", "report=false")


def test_events_enter_the_hash_and_no_events_leaves_it():
    plain, swapped = config(*SMALL, COMPS), config(*SMALL, COMPS, SWAP)
    spec = compositions(plain)[0]
    assert run_hash(plain["env"], spec, 1500, 0) != run_hash(swapped["env"], spec, 1500, 0)
    env = {k: v for k, v in plain["env"].items() if k != "events"}
    assert run_hash(env, spec, 1500, 0) == run_hash(plain["env"], spec, 1500, 0)
    told = compositions(plain)[2]
    assert "events" in told and "events" not in spec and "weights" not in spec


def test_task_events_in_another_order_are_the_same_game(monkeypatch):
    import shepherd.harness.identity

    events = [{"step": 900, "num_creeps": 4}, {"step": 600, "swap": True}]
    env = config(*SMALL)["env"]
    spec = compositions(config(*SMALL))[0]
    written, ordered = {**env, "events": events}, {**env, "events": events[::-1]}
    digest = run_hash(ordered, spec, 1500, 0)
    assert run_hash(written, spec, 1500, 0) == digest
    # in step order they hash as they always have, as written (pinned hashes stay)
    monkeypatch.setattr(shepherd.harness.identity, "_by_step", list)
    assert run_hash(ordered, spec, 1500, 0) == digest
    monkeypatch.undo()
    # one step's events keep their order: it is the order they are applied in
    maps = [{"step": 5, "swap": True}, {"step": 5, "num_creeps": 4}]
    one, other = {**env, "events": maps}, {**env, "events": maps[::-1]}
    assert run_hash(one, spec, 1500, 0) != run_hash(other, spec, 1500, 0)


@pytest.mark.slow
def test_a_sweep_with_events_records_them_and_gives_the_same_bytes_twice(tmp_path):
    cfg = config(*SMALL, COMPS, SWAP)
    folders = [tmp_path / "a", tmp_path / "b"]
    for out in folders:
        run_sweep({**cfg, "out": str(out)}, out, echo=quiet)
    assert files_of(folders[0]) == files_of(folders[1])
    run = folders[0] / "runs/agent=told/seed=0"
    table = pq.read_table(run / "_events.parquet").to_pylist()
    assert [(r["step"], r["scope"], r["change"]) for r in table] == [
        (600, "task", "swap"),
        (600, "agent", "swap"),
    ]
    assert json.loads(table[0]["detail"]) == {"step": 600, "swap": True}
    for name in ("given", "learned", "told"):
        a = (folders[0] / f"runs/agent={name}/seed=1/_events.parquet").read_bytes()
        assert a == (folders[1] / f"runs/agent={name}/seed=1/_events.parquet").read_bytes()
    # before the swap the three agents are one (learned: until a kind pays otherwise)
    steps = read_results(folders[0])
    first = steps[steps.step < 600].pivot_table(
        index=["seed", "step"], columns="agent", values="reward"
    )
    assert (first["given"] == first["told"]).all() and (first["given"] == first["learned"]).all()


@pytest.mark.slow
def test_a_damaged_events_file_is_named_and_its_run_redone(tmp_path):
    cfg = {**config(*SMALL, COMPS, SWAP), "out": str(tmp_path)}
    run_sweep(cfg, tmp_path, echo=quiet)
    damaged = tmp_path / "runs/agent=told/seed=0/_events.parquet"
    damaged.write_bytes(b"PAR1 not really")
    lines = []
    run_sweep(cfg, tmp_path, echo=lambda text, **_: lines.append(text))
    assert any("redoing" in line and "_events.parquet" in line for line in lines)
    assert pq.read_table(damaged).num_rows == 2


@pytest.mark.parametrize(
    "override, message",
    [
        ("env.events=[{step: 99999, swap: true}]", "not within the run's 1500 steps"),
        ("env.events=[{step: 10, colour: 3}]", "unknown key(s) ['colour']"),
        ("agent.weights=learnt", "agent.weights"),
        ("env.events=[{step: 10, num_creeps: 200}]", "num_creeps must be at most 127"),
        ("env.num_creeps=128", "env.num_creeps must be at most 127"),
        (
            "experiment.compositions=[{kind: random, events: [{step: 5, swap: true}]}]",
            "takes no agent events",
        ),
    ],
)
def test_bad_events_are_refused_before_anything_is_written(tmp_path, override, message):
    with pytest.raises(ConfigError) as err:
        config(*SMALL, override)
    assert message in str(err.value)
    assert message in refused(*SMALL, override, f"out={tmp_path / 'x'}", cwd=tmp_path)
    assert not (tmp_path / "x").exists()
