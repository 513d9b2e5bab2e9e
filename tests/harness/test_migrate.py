"""shepherd-migrate (shepherd/harness/migrate.py): a results folder written before random,
greedy and monolithic specs dropped the keys those kinds never read is re-hashed in place,
so a sweep of the same config finds its runs done."""

import json
from pathlib import Path

import pytest
from helpers import composed, in_process, quiet, shepherd
from test_config import MOVED

from shepherd.agents.deep import DEEP_KEYS
from shepherd.harness.checks import check
from shepherd.harness.identity import run_hash
from shepherd.harness.kinds import UNSET
from shepherd.harness.lock import folder_lock
from shepherd.harness.migrate import MOVED_KINDS
from shepherd.harness.schema import ConfigError
from shepherd.harness.store import write_json
from shepherd.harness.sweep import run_sweep


def old_spec(cfg: dict, item: dict) -> dict:
    """The spec b46c8e6 made of composition `item`: `agent` overridden by it, less the deep
    keys and the unset ones (the layout shepherd-migrate reads)."""
    spec = {**cfg["agent"], **item}
    for key in DEEP_KEYS:
        spec.pop(key, None)
    for key, unset in UNSET.items():  # these came later: gone at their unset values
        if spec.get(key, unset) == unset:
            spec.pop(key, None)
    spec["name"] = spec.get("name") or spec["kind"]
    return spec


@pytest.mark.parametrize(
    "overrides",
    [
        "experiment=paper/paper_baselines",
        "experiment=paper/paper_150k",
        "experiment=dims/dims1",
        "experiment=quick",
    ],
)
def test_old_spec_gives_the_hashes_b46c8e6_recorded(overrides):
    # so the folders below are laid out as the old code wrote them
    cfg = composed(overrides)  # MOVED is keyed by the name the experiment records
    before = json.loads(MOVED.read_text())[f"experiment={cfg['experiment']['name']}"]
    items = [i for i in cfg["experiment"]["compositions"] if i.get("kind") in MOVED_KINDS]
    assert items
    for item in items:
        spec = old_spec(cfg, item)
        for seed in (0, 1):
            digest = run_hash(cfg["env"], spec, cfg["steps"], seed)
            assert digest == before[f"agent={spec['name']}/seed={seed}"]


def _old_folder(out: Path, *overrides) -> tuple[dict, dict]:
    """Run a small sweep, then rewrite its _run.json files as b46c8e6 wrote them; the config
    and {_run.json path: the bytes the current code wrote}."""
    cfg = check(composed(*overrides, "steps=60", "workers=1", "report=false"))
    assert not run_sweep(cfg, out, echo=quiet).failed
    written = {p: p.read_bytes() for p in sorted(out.glob("runs/*/*/_run.json"))}
    specs = {
        s["name"]: s for s in (old_spec(cfg, i) for i in cfg["experiment"]["compositions"] or [{}])
    }
    for path in written:
        meta = json.loads(path.read_text())
        meta["config"]["agent"] = spec = specs[meta["agent"]]
        meta["hash"] = run_hash(cfg["env"], spec, cfg["steps"], meta["seed"])
        write_json(path, meta)
    return cfg, written


def _migrate(*args):
    return in_process("migrate", *args)


@pytest.mark.slow
def test_migrated_runs_are_the_current_codes_and_a_sweep_skips_them(tmp_path):
    out = tmp_path / "out"
    cfg, written = _old_folder(out, "experiment=paper/paper_baselines", "seeds=2")
    assert len(written) == 6
    with pytest.raises(ConfigError, match=f"of another config.*`shepherd-migrate {out}` re-hashes"):
        run_sweep(cfg, out, echo=quiet)  # why a migration is needed, and the refusal says so
    result = shepherd("migrate", out, cwd=tmp_path)  # the command's exit 0, in a shell
    assert result.returncode == 0, result.stderr
    assert f"6 run(s) re-hashed, 0 already current in {out}" in result.stdout
    assert {p: p.read_bytes() for p in written} == written  # as the current code writes them
    again = _migrate(out)  # idempotent
    assert again.returncode == 0 and "0 run(s) re-hashed, 6 already current" in again.stdout
    assert {p: p.read_bytes() for p in written} == written
    outcome = run_sweep(cfg, out, echo=quiet)
    assert not outcome.finished and len(outcome.skipped) == 6


def test_a_foreign_run_is_refused_by_name_and_left_as_it_is(tmp_path):
    out = tmp_path / "out"
    _, written = _old_folder(
        out, "experiment=single", "agent=random", "seeds=2", "experiment.name=r"
    )
    first, second = written
    meta = json.loads(first.read_text())
    meta["hash"] = "0" * 16  # not its config's: edited, or another version's game
    write_json(first, meta)
    foreign = first.read_bytes()
    result = _migrate(out)
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert f"refused {first.parent}: its hash is not the one its config gives" in result.stderr
    assert "1 run(s) re-hashed" in result.stdout
    assert first.read_bytes() == foreign and second.read_bytes() == written[second]


def test_a_foreign_folder_is_refused(tmp_path):
    result = _migrate(tmp_path)
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert (
        result.stderr
        == f"shepherd-migrate: error: {tmp_path}: not a shepherd results folder (no runs/)\n"
    )


@pytest.mark.slow
def test_a_busy_folder_is_refused(tmp_path):
    (tmp_path / "runs").mkdir()
    with folder_lock(tmp_path, "a test"):  # a lock of this process: the command in its own
        result = shepherd("migrate", tmp_path, cwd=tmp_path)
    assert result.returncode == 2 and "is in use by a test" in result.stderr
    assert "Traceback" not in result.stderr


def test_a_damaged_record_or_experiment_json_is_named(tmp_path, capsys):
    from shepherd.cli.migrate import main

    out = tmp_path / "out"
    cfg = check(composed("experiment=single", "seeds=2", "steps=100", "workers=1"))
    run_sweep(cfg, out, echo=quiet)
    record = out / "runs/agent=N7/seed=1/_run.json"
    record.write_text("not JSON")
    (out / "experiment.json").write_text('{"config": ')
    assert main([str(out)]) == 0  # left as they are: a sweep redoes the run
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 2, err
    assert err[0].startswith(f"shepherd-migrate: warning: {out}/experiment.json: damaged (not")
    assert err[0].endswith(
        "left as it is (shepherd-run refuses the folder until it is repaired; "
        "overwrite=true starts it afresh)"
    )
    assert err[1].startswith(f"shepherd-migrate: warning: {record.parent}: _run.json: not a JSON")
    assert err[1].endswith("; left as it is (shepherd-run redoes the run)")
    assert record.read_text() == "not JSON"
