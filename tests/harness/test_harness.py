"""The harness: configs compose, runs are deterministic, sweeps resume, bad input is refused."""

import importlib.util
import json
import os
import signal
import subprocess
import sys
import time

import pytest
import shepherd.cli.run  # noqa: F401  (registers the schemas)
from helpers import (
    composed,
    config,
    files_of,
    quiet,
    refused,
    shepherd_run,
    shepherd_start,
    small,
)
from hydra.errors import HydraException

from shepherd.agents import backend
from shepherd.harness.compose import compositions
from shepherd.harness.schema import ConfigError
from shepherd.harness.store import read_results, run_dir
from shepherd.harness.sweep import run_sweep

HAVE_RAY = importlib.util.find_spec("ray") is not None


@pytest.mark.parametrize(
    "experiment,names,seeds,steps",
    [
        ("quick", ["N7", "multi_3_7_23", "random", "greedy"], 4, 50000),
        (
            "paper/paper_fig3",
            [f"N{n}" for n in (5, 10, 20, 30, 40, 50, 60, 70, 80, 90)],
            100,
            150000,
        ),
        ("paper/paper_fig4", ["N3", "N7", "N23", "multi_3_7_23"], 100, 50000),
        ("paper/paper_baselines", ["random", "greedy", "monolithic"], 100, 50000),
        ("paper/paper_fig4_plain", ["N3", "N7", "N23", "multi_3_7_23"], 100, 50000),
        (
            "paper/paper_fig3_plain",
            [f"N{n}" for n in (5, 10, 20, 30, 40, 50, 60, 70, 80, 90)],
            1,
            150000,
        ),
        ("tuning/tuning_velocity", ["tuned", "edges5", "edges7"], 4, 150000),
        (
            "tuning/tuning_edges",
            ["e5", "e5_red05", "e5_g85", "e5_n46", "e5_eps02", "e5_a3", "e5b", "e5c"],
            4,
            50000,
        ),
        ("tuning/tuning_edges_single", ["N7", "N7_e5", "N23", "N23_e5", "N3", "N3_e5"], 4, 50000),
    ],
)
def test_every_experiment_composes(experiment, names, seeds, steps):
    cfg = config(f"experiment={experiment}")
    assert [c["name"] for c in compositions(cfg)] == names
    assert (cfg["seeds"], cfg["steps"], cfg["env"]["num_creeps"]) == (seeds, steps, 8)


@pytest.mark.parametrize(
    "agent", ["shepherd", "plain", "multi_3_7_23", "random", "greedy", "monolithic"]
)
@pytest.mark.slow
def test_every_agent_group_composes(agent):
    cfg = config(f"agent={agent}", "experiment=single")
    assert len(compositions(cfg)) == 1


def test_overrides_reach_every_composition_of_their_agent():
    # a key no composition sets (a composition's own keys win): agent.* reaches those that
    # start from agent, presets.<name>.* those that name the preset
    cfg = config(
        "experiment=paper/paper_fig4",
        "seeds=10",
        "agent.epsilon=0.1",
        "presets.multi_3_7_23.epsilon=0.2",
    )
    assert [c["epsilon"] for c in compositions(cfg)] == [0.1, 0.1, 0.1, 0.2]
    assert cfg["seeds"] == 10


@pytest.mark.parametrize(
    "override,match",
    [
        ("seeds=0", "seeds"),
        ("steps=-5", "steps"),
        ("backend=mpi", "backend"),
        ("env.name=atari", "env.name"),
        ("agent.kind=sarsa", "agent.kind"),
    ],
)
@pytest.mark.slow
def test_bad_values_are_refused_by_name(override, match):
    with pytest.raises(ConfigError, match=match):
        config(override)


@pytest.mark.slow
def test_same_seed_same_bytes_whatever_workers_or_batch(tmp_path):
    outs = []
    for i, extra in enumerate(
        [("workers=1", "batch_size=3"), ("workers=2", "batch_size=1"), ("workers=2",)]
    ):
        out = tmp_path / f"run{i}"
        outcome = run_sweep(small(*extra), out, echo=quiet)
        assert not outcome.failed and len(outcome.finished) == 12
        outs.append(files_of(out))
    assert outs[0] == outs[1] == outs[2] and len(outs[0]) == 12


@pytest.mark.slow
def test_rerun_skips_done_runs_and_redoes_unfinished(tmp_path):
    cfg = small("workers=1")
    first = run_sweep(cfg, tmp_path, echo=quiet)
    assert len(first.finished) == 12
    meta = json.loads((run_dir(tmp_path, "N7", 1) / "_run.json").read_text())
    assert meta["kernels"] == backend.choose(None)  # which path ran, for the record
    assert "numba" in meta["versions"]
    assert json.loads((run_dir(tmp_path, "random", 1) / "_run.json").read_text())["kernels"] is None
    before = files_of(tmp_path)
    again = run_sweep(cfg, tmp_path, echo=quiet)
    assert again.finished == [] and len(again.skipped) == 12
    (run_dir(tmp_path, "N7", 1) / "_run.json").unlink()  # as if killed before finishing
    (run_dir(tmp_path, "random", 2) / ".steps.parquet.tmp-99").write_bytes(b"partial")
    third = run_sweep(cfg, tmp_path, echo=quiet)
    assert third.finished == ["agent=N7/seed=1"]
    assert files_of(tmp_path) == before
    frame = read_results(tmp_path, ["step"])
    assert len(frame) == 12 * 1200 and not frame.duplicated().any()
    extended = run_sweep(small("workers=1", "seeds=4"), tmp_path, echo=quiet)
    assert len(extended.finished) == 4 and len(extended.skipped) == 12


@pytest.mark.slow
def test_results_of_another_config_are_refused_unless_overwrite(tmp_path):
    run_sweep(small("workers=1"), tmp_path, echo=quiet)
    with pytest.raises(
        ConfigError,
        match=r"agent=N7 holds 3 run\(s\) of another config "
        r"\(seeds 0-2; agent.epsilon: 0.05 vs 0.1.*"
        "overwrite=true",
    ):
        run_sweep(small("workers=1", "agent.epsilon=0.1"), tmp_path, echo=quiet)
    assert len(files_of(tmp_path)) == 12  # nothing lost
    done = run_sweep(
        small("workers=1", "agent.epsilon=0.1", "overwrite=true"), tmp_path, echo=quiet
    )
    # only N7 starts from agent: multi_3_7_23 names its preset, random and greedy read no epsilon
    assert len(done.finished) == 3 and len(done.skipped) == 9


@pytest.mark.slow
def test_a_composition_added_to_a_finished_sweep_runs_alone(tmp_path):
    one = ("experiment.compositions=[{kind: random}]",)
    run_sweep(small("workers=1", *one), tmp_path, echo=quiet)
    before = files_of(tmp_path)
    two = ("experiment.compositions=[{kind: random},{kind: greedy}]",)
    added = run_sweep(small("workers=1", *two), tmp_path, echo=quiet)
    assert len(added.finished) == 3 and len(added.skipped) == 3
    assert {k: v for k, v in files_of(tmp_path).items() if k in before} == before
    changed = ("experiment.compositions=[{kind: random},{kind: greedy, gain: 3.0}]",)
    with pytest.raises(
        ConfigError,
        match=r"agent=greedy holds 3 run\(s\) of another config "
        r"\(seeds 0-2; agent.gain: 5.0 vs 3.0",
    ):
        run_sweep(small("workers=1", *changed), tmp_path, echo=quiet)
    with pytest.raises(ConfigError, match="different experiment"):  # another budget
        run_sweep(config("steps=1300", "seeds=3", "workers=1", *two), tmp_path, echo=quiet)
    # a folder written when the identity still listed the compositions resumes
    meta = json.loads((tmp_path / "experiment.json").read_text())
    meta["identity"]["compositions"] = ["as written before"]
    (tmp_path / "experiment.json").write_text(json.dumps(meta))
    assert len(run_sweep(small("workers=1", *two), tmp_path, echo=quiet).skipped) == 6


@pytest.mark.slow
def test_a_failing_batch_is_reported_and_the_others_finish(tmp_path, monkeypatch):
    import shepherd.harness.batch

    real = shepherd.harness.batch.make_agent

    def broken(spec, rules, seeds):
        if spec["kind"] == "random":
            raise RuntimeError("disk on fire")
        return real(spec, rules, seeds)

    monkeypatch.setattr(shepherd.harness.batch, "make_agent", broken)
    outcome = run_sweep(small("workers=1"), tmp_path, echo=quiet)
    log = tmp_path / "errors" / "random-seed0.log"
    assert outcome.failed == {
        f"agent=random/seed={s}": f"RuntimeError: disk on fire (traceback in {log})"
        for s in range(3)
    }
    assert len(outcome.finished) == 9
    assert not list(tmp_path.glob("runs/agent=random/*/_run.json"))
    text = log.read_text()  # the traceback is kept in the folder, the console got one line
    assert text.startswith("agent=random/seed=0, agent=random/seed=1, agent=random/seed=2")
    assert "Traceback" in text and 'raise RuntimeError("disk on fire")' in text
    monkeypatch.setattr(shepherd.harness.batch, "make_agent", real)
    outcome = run_sweep(small("workers=1"), tmp_path, echo=quiet)  # fixed: the rerun does it
    assert len(outcome.finished) == 3 and not log.exists()


@pytest.mark.parametrize(
    "override,match",
    [
        ("agent.offset_resolution=0", "offset_resolution"),
        ("agent.gamma=1.5", "gamma"),
        ("agent.target=soft", "target"),
        ("agent.mode=vote", "mode"),
        ("env.width=0", "width"),
        ("env.collision=floor", "collision"),
        ("agent.velocity_bins=0", "velocity_bins"),
        ("agent.velocity_scale=-1", "velocity_scale"),
        ("agent.velocity_edges=[12,-12]", "velocity_edges"),
        ("agent.velocity_edges=[-12,0,12]", "velocity_bins=4"),
        (
            "experiment.compositions=[] agent=multi_3_7_23 agent.resolutions=[7] "
            "agent.priorities=null agent.red_weights=[0,0]",
            r"one finite number per resolution \[7\]",
        ),
        (
            "experiment.compositions=[] agent=multi_3_7_23 agent.red_weights=[0,-0.25]",
            r"resolution \[3, 7, 23\]",
        ),
        ("experiment.compositions=[] agent=multi_3_7_23 agent.priorities=[1,2,inf]", "priorities"),
        ("agent=shepherd agent.red_weights=[0]", "is for kind=multi"),
        ("agent.red_scale=greens", "agent.red_scale .* one of fixed, green_share"),
    ],
)
def test_bad_agent_and_env_values_are_refused_before_running(override, match):
    with pytest.raises(ConfigError, match=match):
        config(*override.split())


def test_velocity_edges_join_a_spec_only_when_set():
    # absent from every spec that does not set them, so earlier runs keep their hashes
    assert all(
        "velocity_edges" not in c for c in compositions(config("experiment=paper/paper_fig3"))
    )
    (spec,) = compositions(
        config(
            "agent.velocity_edges=[-12,12]", "agent.velocity_bins=3", "experiment.compositions=[]"
        )
    )
    assert spec["velocity_edges"] == [-12, 12]


@pytest.mark.slow
def test_red_weights_join_a_spec_only_when_set():
    assert all("red_weights" not in c for c in compositions(config("experiment=paper/paper_fig3")))
    (spec,) = compositions(
        config("agent=multi_3_7_23", "agent.red_weights=[0,0,-0.25]", "experiment.compositions=[]")
    )
    assert spec["red_weights"] == [0, 0, -0.25]
    assert all("red_scale" not in c for c in compositions(config("experiment=paper/paper_fig3")))
    (spec,) = compositions(config("agent.red_scale=green_share", "experiment.compositions=[]"))
    assert spec["red_scale"] == "green_share"


@pytest.mark.parametrize(
    "args,message",
    [
        (["nosuchkey=1"], "nosuchkey"),
        (["agent=nosuch"], "agent/nosuch"),
        (["agent.alpha=fast"], "alpha"),
    ],
)
def test_overrides_hydra_cannot_compose_are_refused_naming_them(args, message):
    # Hydra's own errors: shepherd-run exits 2 with them in one line (test_a_bad_override_...)
    with pytest.raises(HydraException) as caught:
        composed("seeds=1", "steps=50", *args)
    assert message in f"{caught.value} {caught.value.__cause__}"


@pytest.mark.parametrize(
    "args,message",
    [
        (["steps=0"], "steps must be a positive integer"),
        (["out=/proc/shepherd-cannot-write"], "not a writable folder"),
    ],
)
def test_cli_bad_values_are_refused_with_a_message(args, message, tmp_path):
    assert message in refused("seeds=1", "steps=50", *args, cwd=tmp_path)
    assert not list(tmp_path.iterdir())


@pytest.mark.slow
def test_a_bad_override_exits_2_in_one_line_and_no_traceback(tmp_path):
    result = shepherd_run("seeds=1", "steps=50", "nosuchkey=1", cwd=tmp_path)
    assert result.returncode == 2, result.stderr
    assert "Could not override 'nosuchkey'" in result.stderr
    assert "Traceback" not in result.stderr
    assert result.stderr.startswith("shepherd-run: error: ") and result.stderr.count("\n") == 1
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize(
    "override, line",
    [
        (
            "agent.n_step=2.5",
            "Error merging override agent.n_step=2.5 (Value '2.5' of type 'float' could not be "
            "converted to Integer)",
        ),
        (
            "agent.tiling_offsets=[1,3]",
            "Error merging override agent.tiling_offsets=[1,3] (Cannot convert 'list' to "
            "string: '[1, 3]')",
        ),
        (
            "nosuchkey=1",
            "Could not override 'nosuchkey'. To append to your config use +nosuchkey=1 (Key "
            "'nosuchkey' not in 'Config')",
        ),
        ("agent=nosuch", "In 'config': Could not find 'agent/nosuch'; Available options in "),
    ],
)
def test_hydras_refusals_are_one_line(override, line):
    from helpers import composed
    from hydra.errors import HydraException
    from shepherd.cli.run import hydra_error_line

    with pytest.raises(HydraException) as err:
        composed(override)
    text = hydra_error_line(err.value)
    assert text.startswith(line) and "\n" not in text, text
    assert "search path" not in text  # the options' list ends where Hydra's next section starts


@pytest.mark.slow
def test_cli_runs_and_multirun_gives_each_job_its_folder(tmp_path):
    one = shepherd_run("seeds=2", "steps=300", "workers=2", cwd=tmp_path)
    assert one.returncode == 0, one.stderr
    assert len(list((tmp_path / "outputs/quick/runs").glob("*/*/steps.parquet"))) == 8
    multi = shepherd_run(
        "-m", "seeds=1,2", "steps=200", "experiment=single", "workers=1", cwd=tmp_path
    )
    assert multi.returncode == 0, multi.stderr
    jobs = sorted((tmp_path / "outputs/multirun").glob("*/[0-9]*"))
    assert [len(list(j.glob("runs/*/*/steps.parquet"))) for j in jobs] == [1, 2]


@pytest.mark.slow
def test_sigkill_leaves_nothing_that_reads_as_finished(tmp_path):
    steps = 10000  # long enough a run that the kill lands with runs left to do
    args = ["experiment=single", "seeds=5", f"steps={steps}", "batch_size=1", "workers=1"]
    args.append(f"out={tmp_path}")
    proc = shepherd_start(*args, cwd=tmp_path, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 120
    while time.time() < deadline and len(list(tmp_path.glob("runs/*/*/_run.json"))) < 2:
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    done = [json.loads(p.read_text()) for p in tmp_path.glob("runs/*/*/_run.json")]
    assert 2 <= len(done) < 5 and all(d["status"] == "done" for d in done)
    frame = read_results(tmp_path, ["step"])
    assert len(frame) == len(done) * steps
    rerun = shepherd_run(*args, cwd=tmp_path)
    assert rerun.returncode == 0, rerun.stderr
    assert len(read_results(tmp_path, ["step"])) == 5 * steps


@pytest.mark.skipif(not HAVE_RAY, reason="ray is not installed (pip install -e '.[ray]')")
@pytest.mark.slow
def test_ray_backend_gives_the_local_bytes(tmp_path):
    import ray

    events = "env.events=[{step: 500, swap: true}]"  # events happen at one step everywhere
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        run_sweep(small("backend=ray", events), tmp_path / "ray", echo=quiet)
    finally:
        ray.shutdown()
    run_sweep(small("workers=1", events), tmp_path / "local", echo=quiet)
    assert files_of(tmp_path / "ray") == files_of(tmp_path / "local") != {}
    logs = [
        sorted(p.read_bytes() for p in (tmp_path / b).glob("runs/*/*/_events.parquet"))
        for b in ("ray", "local")
    ]
    assert logs[0] == logs[1] and len(logs[0]) == 12  # 4 compositions x 3 seeds


@pytest.mark.slow
def test_ctrl_c_in_process_stops_cleanly_and_keeps_what_finished(tmp_path):
    steps = 10000  # long enough a run that Ctrl-C lands with runs left to do
    args = ["experiment=single", "seeds=6", f"steps={steps}", "batch_size=1", "workers=1"]
    proc = shepherd_start(*args, f"out={tmp_path}", cwd=tmp_path)
    deadline = time.time() + 120
    while time.time() < deadline and len(list(tmp_path.glob("runs/*/*/_run.json"))) < 1:
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGINT)  # as a terminal's Ctrl-C: the whole group
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert "interrupted" in err and "Traceback" not in err
    kept = len(read_results(tmp_path, ["step"])) // steps
    assert 1 <= kept < 6
    assert not list(tmp_path.glob("runs/*/*/.*tmp*"))


@pytest.mark.slow
def test_env_ple_runs_through_the_adapter(tmp_path, monkeypatch):
    import fake_ple

    fake_ple.install(monkeypatch)
    outcome = run_sweep(small("workers=1", "env=ple", "seeds=2", "steps=300"), tmp_path, echo=quiet)
    assert not outcome.failed and len(outcome.finished) == 8
    ours = run_sweep(small("workers=1", "seeds=2", "steps=300"), tmp_path / "ours", echo=quiet)
    assert len(ours.finished) == 8
    theirs, mine = read_results(tmp_path), read_results(tmp_path / "ours")
    # the stand-in PLE is a transcription of the real one: the same game, the same results
    assert theirs.reward.sum() == mine.reward.sum()


def test_env_ple_without_ple_is_refused_up_front(monkeypatch):
    monkeypatch.setitem(sys.modules, "ple", None)  # as where it is not installed
    with pytest.raises(ConfigError, match=r"env=ple: .*'ple'\) is not installed"):
        config("env=ple")
    with pytest.raises(ConfigError, match="two axes"):  # what is wrong for PLE comes first
        config("env=ple", "env.dims=3")


@pytest.mark.slow
def test_first_seed_shifts_the_seeds(tmp_path):
    outcome = run_sweep(
        small("workers=1", "seeds=2", "first_seed=1000", "experiment=single"), tmp_path, echo=quiet
    )
    assert outcome.finished == ["agent=N7/seed=1000", "agent=N7/seed=1001"]
    with pytest.raises(ConfigError, match="first_seed"):
        config("first_seed=-1")


@pytest.mark.slow
def test_tuning_experiment_composes_on_disjoint_seeds():
    cfg = config("experiment=tuning/tuning")
    assert cfg["first_seed"] == 1000 and len(compositions(cfg)) == 5
    for name in ("tuning/tuning_multi", "tuning/tuning_150k"):
        cfg = config(f"experiment={name}")
        assert cfg["first_seed"] == 1000 and cfg["agent"]["shared"] is False


def test_tuned_and_plain_experiments_differ_only_by_the_agent_defaults():
    tuned = {c["name"]: c for c in compositions(config("experiment=paper/paper_fig4"))}
    plain = {c["name"]: c for c in compositions(config("experiment=paper/paper_fig4_plain"))}
    assert (tuned["N7"]["velocity_bins"], tuned["N7"]["red_weight"], tuned["N7"]["shared"]) == (
        3,
        -0.25,
        True,
    ) and tuned["N7"]["gamma"] == 0.8
    assert (plain["N7"]["velocity_bins"], plain["N7"]["red_weight"], plain["N7"]["shared"]) == (
        1,
        -1.0,
        False,
    )
    assert tuned["multi_3_7_23"]["priorities"] == [0.25, 0.5, 1.0]
    assert plain["multi_3_7_23"]["priorities"] is None


@pytest.mark.parametrize(
    "experiment,name",
    [
        ("quick", "multi_3_7_23"),
        ("paper/paper_fig4", "multi_3_7_23"),
        ("paper/paper_150k", "multi_3_7_23"),
    ],
)
def test_reported_tuned_multi_is_agent_multi_3_7_23(experiment, name):
    # the experiments spell the tuned Multi-Shepherd out; it must stay conf/agent's
    # (paper_vs_deep's, which needs the deep extra to compose: tests/agents/test_deep.py)
    (default,) = compositions(config("agent=multi_3_7_23", "experiment=single"))
    spec = {c["name"]: c for c in compositions(config(f"experiment={experiment}"))}[name]
    keys = set(default) - {"name"}
    assert {k: spec.get(k) for k in keys} == {k: default[k] for k in keys}


def test_a_composition_too_big_for_memory_is_refused_before_any_run():
    from shepherd.harness.plan import check_run_fits, q_bytes_per_run

    n90 = {
        "kind": "shepherd",
        "name": "N90",
        "resolutions": [90],
        "velocity_bins": 3,
        "shared": False,
    }
    assert q_bytes_per_run(n90) == 8100 * 9 * 5 * 8100 * 4  # 11.0 GiB
    assert q_bytes_per_run({**n90, "shared": True}) == 9 * 9 * 5 * 179**2 * 4
    with pytest.raises(ConfigError, match=r"N90: one run's Q-values need 11.0 GiB, more than"):
        check_run_fits(n90, 2, 1000, memory=8 * 2**30)
    check_run_fits({**n90, "shared": True}, 2, 1000, memory=8 * 2**30)  # 52 MB: fine
    with pytest.raises(ConfigError, match=r"step log of steps=1,000,000,000,000 needs 6519"):
        check_run_fits({**n90, "shared": True}, 2, 10**12, memory=8 * 2**30)


def test_the_memory_check_counts_tilings_and_the_shepherds_events_add():
    from shepherd.harness.factory import make_agent, world_of
    from shepherd.harness.plan import check_run_fits, q_bytes_per_run

    def q_bytes(agent) -> int:  # what the built agent holds at step 0
        core = getattr(agent, "core", agent)
        members = core.shepherds + core.silent  # a silent Shepherd is made at step 0
        return sum(t.table.q.nbytes for m in members for t in getattr(m, "tiles", [m]))

    single = ("experiment=single", "agent=multi_3_7_23")
    cfg = config(*single, "agent.tilings=[1,2,3]")
    (spec,) = compositions(cfg)
    assert q_bytes_per_run(spec) == q_bytes(make_agent(spec, world_of(cfg["env"]), [0]))
    (silent,) = compositions(config(*single, "agent.events=[{step: 5, add: 11, silent: true}]"))
    assert q_bytes_per_run(silent) == q_bytes(make_agent(silent, world_of(cfg["env"]), [0]))
    (spec,) = compositions(config(*single, "agent.events=[{step: 5, add: 3000}]"))
    with pytest.raises(ConfigError, match=r"Q-values need 150.8 GiB, .*agent.events add"):
        check_run_fits(spec, 2, 1000, memory=8 * 2**30)
    with pytest.raises(ConfigError, match=r"agent.tilings .* must be at most 32 .*got 33"):
        config(*single, "agent.tilings=33")


@pytest.mark.parametrize("brake", ["env.brake=true", "agent.brake=true"])
def test_the_memory_check_counts_the_brake_action(brake):
    from shepherd.harness.factory import composition_env, make_agent, world_of
    from shepherd.harness.plan import q_bytes_per_run, sized

    cfg = config("env=pointmass", "experiment=single", "agent=maze_multi", brake)
    (spec,) = compositions(cfg)
    world = world_of(composition_env(spec, cfg["env"]))
    agent = getattr(make_agent(spec, world, [0]), "core", None) or make_agent(spec, world, [0])
    built = sum(m.table.q.nbytes for m in agent.shepherds)
    assert world.num_actions == 6
    assert q_bytes_per_run(sized(spec, cfg["env"]["brake"])) == built


@pytest.mark.parametrize("runs_in_memory,fits", [(3, True), (2, True), (1.999, False)])
@pytest.mark.slow
def test_the_memory_check_counts_the_runs_that_execute_at_once(monkeypatch, runs_in_memory, fits):
    import shepherd.harness.plan

    cfg = small("workers=2", "batch_size=1")
    n23 = {
        "kind": "shepherd",
        "name": "N23",
        "resolutions": [23],
        "velocity_bins": 1,
        "shared": False,
    }
    one = shepherd.harness.plan.run_bytes(n23, 2, cfg["steps"])  # 23^4 * 5 * 4 bytes + the log
    monkeypatch.setattr(shepherd.harness.plan, "machine_memory", lambda: int(runs_in_memory * one))
    todo = [(n23, [(0, "a"), (1, "b"), (2, "c")])]
    if fits:
        assert len(shepherd.harness.plan.batches_of(cfg, todo)) == 3
    else:
        with pytest.raises(
            ConfigError,
            match=r"the 2 batches that run at once \(workers=2\) "
            r"need .*composition N23 .*use workers=1",
        ):
            shepherd.harness.plan.batches_of(cfg, todo)


def test_batches_shrink_to_what_fits_workers_at_a_time(monkeypatch):
    import shepherd.harness.plan

    n23 = {
        "kind": "shepherd",
        "name": "N23",
        "resolutions": [23],
        "velocity_bins": 1,
        "shared": False,
    }
    cfg = small("workers=2")
    one = shepherd.harness.plan.run_bytes(n23, 2, cfg["steps"])
    monkeypatch.setattr(shepherd.harness.plan, "machine_memory", lambda: 4 * one)
    batches = shepherd.harness.plan.batches_of(cfg, [(n23, [(s, str(s)) for s in range(6)])])
    assert [len(b["seeds"]) for b in batches] == [2, 2, 2]  # 3 each would need 6 at once


def test_backend_ray_without_ray_is_refused_before_anything_is_written(tmp_path, monkeypatch):
    from helpers import composed

    monkeypatch.setitem(sys.modules, "ray", None)  # as where it is not installed
    out = tmp_path / "out"
    out.mkdir()  # a folder the sweep would lock and write experiment.json into
    with pytest.raises(ConfigError, match="backend=ray needs Ray"):
        run_sweep(composed("backend=ray", "seeds=1", "steps=100"), out, echo=quiet)
    assert list(out.iterdir()) == []


def test_a_refused_sweep_leaves_no_folder(tmp_path, monkeypatch):
    import shepherd.harness.plan

    monkeypatch.setattr(shepherd.harness.plan, "machine_memory", lambda: 1)  # nothing fits
    with pytest.raises(ConfigError, match="one run's Q-values need"):
        run_sweep(small("workers=1"), tmp_path / "out", echo=quiet)
    assert not (tmp_path / "out").exists()
