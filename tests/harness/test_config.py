"""The harness config (schema, kinds, compose, checks): bad values are refused up front, by
name; valid configs keep their run hashes."""

import importlib.util
import json
import re
import sys
from pathlib import Path

import pytest
import shepherd.cli.run  # noqa: F401  (registers the schemas)
from shepherd.conf import CONF_DIR, experiment_choice, experiment_choices

from shepherd.agents.deep import DEEP_KINDS
from shepherd.checks import NAME_PATTERN, safe_name
from shepherd.harness.checks import check
from shepherd.harness.compose import compositions
from shepherd.harness.identity import run_hash
from shepherd.harness.schema import FLOAT_KEYS, MAX_SEED, ConfigError
from shepherd.harness.sweep import run_sweep
from tests.helpers import (
    EVERY_CONFIG,
    HAVE_OPTUNA,
    composed,
    is_search,
    refused,
    shepherd_run,
    shipped_experiments,
)

ROOT = Path(__file__).resolve().parents[2]
CONF = CONF_DIR
HASHES = Path(__file__).resolve().parents[1] / "data" / "run-hashes.json"
#: The hashes, before issue 15, of the entries of HASHES that it moved (see the test).
MOVED = Path(__file__).resolve().parents[1] / "data" / "run-hashes-moved.json"
HAVE_SB3 = importlib.util.find_spec("stable_baselines3") is not None
HAVE_ROBOTICS = importlib.util.find_spec("gymnasium_robotics") is not None
#: Agent presets for goal tasks only (sac, HER, the scripted controller), pinned on the
#: env they play.
GOAL_PRESETS = {
    name: ["env=pointmaze"]
    for name in (
        "sac_her",
        "dqn_maze",
        "scripted",
        "maze_multi_fine",
        "sac_her_realtime",
        "dqn_maze_realtime",
    )
}


def overrides_of(key: str) -> list[str]:
    """The overrides of a key of HASHES: its `experiment=<name>` is the name the experiment
    records (its results folder), which conf/experiment/ files under a folder, e.g.
    "experiment=maze_umaze" -> ["experiment=maze/maze_umaze"]."""
    first, *rest = key.split()
    return [f"experiment={experiment_choice(first.split('=', 1)[1])}", *rest]


def run_hashes() -> dict:
    """{experiment: {"agent=<name>/seed=<s>": run hash}} for every conf/experiment/**/*.yaml,
    and for every conf/agent/*.yaml as experiment=single ("agent=<group>").

    Configs are checked first (so a check that altered cfg would show here), except those
    with a deep kind when the deep extra is missing, or on PointMaze when the maze extra is:
    their specs need neither to build."""
    recorded = experiment_choices()  # keyed by each experiment's recorded name
    runs = [[f"experiment={name}"] for name in shipped_experiments()]
    runs += [
        ["experiment=single", f"agent={p.stem}"] + GOAL_PRESETS.get(p.stem, [])
        for p in sorted((CONF / "agent").glob("*.yaml"))
    ]
    hashes = {}
    for overrides in runs:
        choice = overrides[0].split("=", 1)[1]
        key = " ".join([f"experiment={recorded[choice]}", *overrides[1:]])
        cfg = composed(*overrides)
        deep = any(s["kind"] in DEEP_KINDS for s in compositions(cfg))
        maze = cfg["env"]["name"] == "pointmaze"
        if (HAVE_SB3 or not deep) and (HAVE_ROBOTICS or not maze):
            cfg = check(cfg)
        seeds = range(cfg["first_seed"], cfg["first_seed"] + cfg["seeds"])
        hashes[key] = {
            f"agent={spec['name']}/seed={seed}": run_hash(cfg["env"], spec, cfg["steps"], seed)
            for spec in compositions(cfg)
            for seed in seeds
        }
    return hashes


#: Experiments pinned after dead first deals were re-dealt: their pins are the new hashes.
PINNED_AFTER_REDEAL = (
    "lifelong_add",
    "lifelong_flip",
    "lifelong_flip_deep",
    "lifelong_quick",
    "paper_tiled",
    "paper_fig4_tiled",
)
#: Experiments of which only these seeds were pinned before the re-deal (paper_fig3 ran one
#: seed until issue 18 made it 100: seeds 1-99 are pinned with their new hashes)
PINNED_BEFORE_REDEAL_SEEDS = {"paper_fig3": {0}}


def pinned() -> dict:
    """tests/data/run-hashes.json: {overrides: {run: hash}}, without the searches (tune_*)
    where their sweeper plugin is not installed, as they compose only with it."""
    recorded = json.loads(HASHES.read_text())
    if HAVE_OPTUNA:
        return recorded
    return {e: r for e, r in recorded.items() if not is_search(overrides_of(e)[0].split("=", 1)[1])}


def dead_first_deals() -> set[tuple[str, str]]:
    """(experiment, run) of the runs pinned before dead first deals were re-dealt whose
    first deal has no green creep."""
    from shepherd.env import Rules, first_deal_is_dead
    from shepherd.harness.envs import game_args

    dead = set()
    for experiment, runs in pinned().items():
        env = composed(*overrides_of(experiment))["env"]
        if env["name"] not in ("waterworld", "ple"):
            continue  # a goal task: no creeps are dealt
        if experiment.removeprefix("experiment=") in PINNED_AFTER_REDEAL:
            continue
        rules = Rules(**game_args(env))
        before = PINNED_BEFORE_REDEAL_SEEDS.get(experiment.removeprefix("experiment="))
        for run in runs:
            seed = int(run.rsplit("seed=", 1)[1])
            if (before is None or seed in before) and first_deal_is_dead(rules, seed):
                dead.add((experiment, run))
    return dead


@pytest.mark.slow
@EVERY_CONFIG
def test_every_shipped_config_keeps_its_run_hashes():
    # a run's hash is the fingerprint of its spec: a check that retyped or rewrote any value
    # of a valid config would make every stored run of it look like another config. The
    # file holds the hashes before dead first deals were re-dealt (docs/reproduction.md):
    # exactly those runs (seed 17 of the 100-seed experiments) moved
    recorded, now, dead = pinned(), run_hashes(), dead_first_deals()
    assert now.keys() == recorded.keys()
    moved = {(e, r) for e in now for r in now[e] if now[e][r] != recorded[e].get(r)}
    assert moved == dead and {r.rsplit("/", 1)[1] for _, r in dead} == {"seed=17"}
    assert all(now[e].keys() == recorded[e].keys() for e in now)


#: WaterWorld experiments made after issue 15: their greedy runs never had the old keys
AFTER_ISSUE_15 = (
    "experiment=tuning_tilings",
    "experiment=tuning_nstep",
    "experiment=tuning_tiles_nstep",
    "experiment=paper_tiled",
    "experiment=tuning_offsets",
    "experiment=tuning_realtime",
    "experiment=tuning_tiled_epsilon",
    "experiment=tuning_tiled_e0",
)


@pytest.mark.slow
@EVERY_CONFIG
def test_exactly_the_kinds_that_record_fewer_keys_moved():
    # issue 15: random, greedy and monolithic specs dropped the keys those kinds never
    # read (shepherd-migrate re-hashes their stored runs), and tuning_velocity's `tuned`
    # runs on its frozen stage again (three uniform velocity bins, as its table in
    # docs/tuning.md), not on today's multi_3_7_23 less hand pins. Every other run of every
    # shipped config kept its hash; MOVED holds what the moved ones had before.
    moved_kinds = ("random", "greedy", "monolithic")
    before, now = json.loads(MOVED.read_text()), pinned()
    kinds = {
        (e, f"agent={s['name']}"): s["kind"]
        for e in now
        for s in compositions(composed(*overrides_of(e)))
    }
    waterworld = [
        e
        for e in now
        if composed(*overrides_of(e))["env"]["name"] in ("waterworld", "ple")
        and e not in AFTER_ISSUE_15
    ]
    # (the goal tasks came after issue 15: their random runs never had the old keys)
    expected = {
        (e, r) for e in waterworld for r in now[e] if kinds[e, r.split("/")[0]] in moved_kinds
    }
    expected |= {("experiment=tuning_velocity", f"agent=tuned/seed={s}") for s in range(1000, 1004)}
    assert {(e, r) for e in before for r in before[e]} == expected
    assert all(before[e][r] != now[e][r] for e, r in expected)


ESCAPED = "shepherd-escaped-experiment"  # where experiment.name=../../<it> would write


@pytest.mark.parametrize(
    "args,message",
    [
        # a composition is typed as `agent` is (raw tracebacks before)
        (
            ["experiment.compositions=[{kind: shepherd, alpha: abc}]"],
            "experiment.compositions[0]: alpha must be of type float (as agent.alpha), got 'abc'",
        ),
        (
            ["experiment.compositions=[{kind: shepherd, resolutions: 7}]"],
            "experiment.compositions[0]: resolutions must be of type list[int]",
        ),
        (
            ["experiment.compositions=[{name: s, kind: shepherd, shared: 'yes'}]"],
            "experiment.compositions[0] (s): shared must be of type bool",
        ),
        # no resolution to derive a name from (an IndexError before)
        (
            ["experiment=single", "agent.resolutions=[]"],
            "agent.resolutions must list at least one resolution for kind shepherd, got []",
        ),
        (
            ["experiment.compositions=[{kind: multi, resolutions: []}]"],
            "experiment.compositions[0]: agent.resolutions must list at least one resolution",
        ),
        # a negative near-tie width: the Multi-Shepherd acted at random
        (
            ["experiment=single", "agent=multi_3_7_23", "agent.tolerance=-1"],
            "agent.tolerance (composition multi_3_7_23) must be a finite number >= 0",
        ),
        # inf and NaN: the agents refused them only in the workers, after experiment.json
        (["agent.q_init=inf"], "agent.q_init (composition N7) must be a finite number, got inf"),
        (["agent.green_weight=nan"], "agent.green_weight (composition N7) must be a finite number"),
        (["agent.red_weight=-inf"], "agent.red_weight (composition N7) must be a finite number"),
        (
            ["experiment=single", "agent=multi_3_7_23", "agent.red_weights=[0,0,-inf]"],
            "agent.red_weights (composition multi_3_7_23) must be a list of finite numbers",
        ),
        (
            ["experiment=single", "agent=multi_3_7_23", "agent.priorities=[0.25,nan,1]"],
            "agent.priorities (composition multi_3_7_23) must be a list of finite numbers",
        ),
        (
            ["experiment=single", "agent=greedy", "agent.gain=inf"],
            "agent.gain (composition greedy) must be a finite number",
        ),
        (["agent.velocity_scale=inf"], "agent.velocity_scale (composition N7) must be a finite"),
        (
            ["agent.velocity_edges=[-12,inf]", "agent.velocity_bins=3"],
            "agent.velocity_edges (composition N7) must be a list of finite numbers",
        ),
        (
            ["experiment=single", "agent=dqn", "agent.learning_rate=inf"],
            "agent.learning_rate (composition dqn) must be a finite number",
        ),
        # (the game's were refused up front already: pinned here with the others)
        (["env.tick_reward=nan"], "env.tick_reward must be a finite number"),
        (["env.win_reward=inf"], "env.win_reward must be a finite number"),
        # the game's RandomState takes seeds up to 2**32 - 1
        (
            [f"first_seed={MAX_SEED + 1}"],
            f"first_seed + seeds - 1 = {MAX_SEED + 1} is past the largest seed {MAX_SEED}",
        ),
        # a composition names a loaded preset, and only AgentConfig's keys
        (
            ["experiment.compositions=[{preset: multi_3_7_24}]"],
            "experiment.compositions[0]: preset 'multi_3_7_24' is not a loaded preset; "
            "loaded: dqn, dqn_maze, dqn_maze_realtime, dqn_tuned, greedy, maze_multi, "
            "maze_multi_fine, maze_shepherd, monolithic, "
            "multi_3_7_23, multi_tiled, multi_tiled_realtime, plain, ppo, ppo_tuned, random, "
            "sac_her, sac_her_realtime, scripted, shepherd",
        ),
        (
            ["experiment.compositions=[{kind: shepherd, alpah: 0.3}]"],
            "unknown key(s) ['alpah'] in a composition of experiment quick; allowed: ['alpha',",
        ),
        (
            ["+agent@presets.bad=random", "+presets.bad.alpah=1"],
            "unknown key(s) ['alpah'] in presets.bad; allowed: ['alpha',",
        ),
        # names become folders
        (["experiment=single", "agent.name=../../../x"], "agent.name must match"),
        (["experiment=single", "agent.name=a/b"], "agent.name must match"),
        ([f"experiment.name=../../{ESCAPED}"], "experiment.name must match"),
        (
            ["experiment.compositions=[{name: 'a=b', kind: random}]"],
            "experiment.compositions[0].name must match",
        ),
        # sb3 arguments that write outside out= or leave the CPU (named with or without sb3)
        (
            ["experiment=single", "agent=dqn", "+agent.sb3_kwargs.tensorboard_log=tb"],
            "agent.sb3_kwargs.tensorboard_log (composition dqn) cannot be set: it writes",
        ),
        (
            ["experiment=single", "agent=ppo", "+agent.sb3_kwargs.device=cuda"],
            "agent.sb3_kwargs.device (composition ppo) cannot be set",
        ),
    ],
)
def test_cli_refuses_bad_values_before_writing_anything(args, message, tmp_path):
    assert message in refused("seeds=1", "steps=50", *args, cwd=tmp_path)
    assert not list(tmp_path.iterdir())  # no outputs/, no results folder
    assert not (tmp_path.parent / ESCAPED).exists()  # nor beside it


@pytest.mark.slow
def test_a_refusal_exits_2_in_one_line_without_a_traceback(tmp_path):
    # the exit path every refusal above takes from the command line
    result = shepherd_run("seeds=1", "steps=50", "agent.q_init=inf", cwd=tmp_path)
    assert result.returncode == 2, result.stderr
    assert result.stderr == (
        "shepherd-run: error: agent.q_init (composition N7) must be a finite number, got inf\n"
    )
    assert not list(tmp_path.iterdir())  # no outputs/, no results folder


def single(**agent) -> dict:
    """experiment=single's config with one composition `agent`, unchecked."""
    cfg = composed("experiment=single")
    cfg["experiment"]["compositions"] = [agent]
    return cfg


MULTI = dict(preset="plain", kind="multi", resolutions=[3, 7])  # over agent=shepherd
FLOAT_KEY_KINDS = {
    "priorities": MULTI,
    "red_weights": MULTI,
    "learning_rate": dict(kind="dqn"),
    "gain": dict(kind="greedy"),
}


@pytest.mark.parametrize("key", FLOAT_KEYS)
@pytest.mark.parametrize("bad", [float("inf"), float("-inf"), float("nan")])
@pytest.mark.slow
def test_every_float_key_must_be_finite(key, bad):
    base = FLOAT_KEY_KINDS.get(key, dict(kind="shepherd"))
    many = key in ("priorities", "red_weights", "velocity_edges")
    value = [1.0, bad] if many else bad
    extra = dict(velocity_bins=3) if key == "velocity_edges" else {}
    with pytest.raises(ConfigError, match=rf"^agent\.{key} \(composition \w+\) must be a"):
        check(single(**base, **extra, **{key: value}))
    if base["kind"] == "dqn" and importlib.util.find_spec("stable_baselines3") is None:
        return  # a finite value goes on to the deep extra's checks, which need sb3
    check(single(**base, **extra, **{key: [1.0, 2.0] if many else 0.5}))  # finite: fine


@pytest.mark.parametrize(
    "key,value",
    [
        ("alpha", "abc"),
        ("alpha", "0.3"),
        ("alpha", True),
        ("alpha", None),
        ("resolutions", 7),
        ("resolutions", ["a"]),
        ("resolutions", [7.0]),
        ("priorities", 3),
        ("shared", 1),
        ("shared", "yes"),
        ("sb3_kwargs", 3),
        ("name", 7),
        ("velocity_edges", "x"),
    ],
)
def test_a_composition_value_of_another_type_is_refused(key, value):
    cfg = single(**dict(kind="shepherd", **{key: value}))
    with pytest.raises(
        ConfigError,
        match=rf"^experiment\.compositions\[0\]: {key} must be "
        rf"of type .*got {re.escape(repr(value))}$",
    ):
        check(cfg)


def test_a_typed_composition_keeps_its_values_as_written():
    # ints where AgentConfig says float are taken but not converted: the spec, so the run
    # hash, keeps [0, -1] as written (conf/experiment/*.yaml write red_weights so)
    cfg = single(**MULTI, red_weights=[0, -1], tolerance=1, gamma=1, name="m")
    (spec,) = compositions(check(cfg))
    assert spec["red_weights"] == [0, -1] and [type(v) for v in spec["red_weights"]] == [int, int]
    assert type(spec["tolerance"]) is int and type(spec["gamma"]) is int


@pytest.mark.parametrize("tolerance,ok", [(0.0, True), (0.01, True), (-1e-9, False)])
def test_tolerance_is_at_least_zero(tolerance, ok):
    cfg = single(**MULTI, mode="lexicographic", tolerance=tolerance)
    if ok:
        check(cfg)
    else:
        with pytest.raises(ConfigError, match=r"agent\.tolerance \(composition multi_3_7\)"):
            check(cfg)


@pytest.mark.slow
def test_the_last_seed_is_the_largest_the_game_takes(tmp_path):
    from shepherd.env.waterworld.spawn import CreepSource

    check(composed(f"first_seed={MAX_SEED}", "seeds=1"))
    with pytest.raises(ConfigError, match=rf"first_seed \+ seeds - 1 = {MAX_SEED + 1} "):
        check(composed(f"first_seed={MAX_SEED}", "seeds=2"))
    with pytest.raises(ValueError):  # the bound is the game's: one past it does not seed
        CreepSource(MAX_SEED + 1, 0.0, 40.0, 1.0)
    cfg = check(
        composed(
            f"first_seed={MAX_SEED}",
            "seeds=1",
            "steps=30",
            "workers=1",
            "experiment.compositions=[{kind: shepherd, resolutions: [3]}]",
        )
    )
    outcome = run_sweep(cfg, tmp_path, echo=lambda *a, **k: None)  # and the last one runs
    assert outcome.finished == [f"agent=N3/seed={MAX_SEED}"] and not outcome.failed


GOOD_NAMES = ["N7", "multi_3_7_23", "a.b+c-d", "_x", "+x", "1", "x" * 100]
BAD_NAMES = [
    "",
    ".",
    "..",
    ".hidden",
    "-x",
    "a/b",
    "../x",
    "a=b",
    "a b",
    "x" * 101,
    "é",
    "a\\b",
    "a\n",
]


@pytest.mark.parametrize("name", GOOD_NAMES)
@pytest.mark.slow
def test_safe_names_pass(name):
    assert safe_name("n", name) == name and re.fullmatch(NAME_PATTERN, name)
    check(composed(f"experiment.name={name}"))
    if name[0].isalpha():  # a composition's must also read back (tests/harness/test_dataset.py)
        check(single(kind="random", name=name))
    else:
        with pytest.raises(ConfigError, match="must start with a letter"):
            check(single(kind="random", name=name))


@pytest.mark.parametrize("name", BAD_NAMES)
def test_unsafe_names_are_refused_naming_the_pattern(name):
    assert re.fullmatch(NAME_PATTERN, name) is None
    pattern = re.escape(f"must match {NAME_PATTERN} (letters, digits")
    cfg = composed()
    cfg["experiment"]["name"] = name
    with pytest.raises(ConfigError, match=rf"^experiment\.name {pattern}"):
        check(cfg)
    if not name:  # an empty composition or agent name means "derive one"
        return
    with pytest.raises(ConfigError, match=rf"^experiment\.compositions\[0\]\.name {pattern}"):
        check(single(kind="random", name=name))
    cfg = composed("experiment=single")
    cfg["agent"]["name"] = name
    with pytest.raises(ConfigError, match=rf"^agent\.name {pattern}"):
        check(cfg)


@pytest.mark.slow
@EVERY_CONFIG
def test_every_derived_name_is_safe():
    names = {s["name"] for key in pinned() for s in compositions(composed(*overrides_of(key)))}
    assert names and all(re.fullmatch(NAME_PATTERN, n) for n in names)


def _without_sb3(monkeypatch):
    monkeypatch.setitem(sys.modules, "stable_baselines3", None)  # import now raises


@pytest.mark.parametrize(
    "kwargs,message",
    [
        ({"tensorboard_log": "runs/tb"}, r"sb3_kwargs\.tensorboard_log .* outside out="),
        ({"device": "cuda"}, r"sb3_kwargs\.device .* on the CPU"),
        (
            {"replay_buffer_kwargs": {"device": "cuda"}},
            r"sb3_kwargs\.replay_buffer_kwargs\.device .* on the CPU",
        ),
        ({"replay_buffer_class": "DictReplayBuffer"}, r"replay_buffer_class .* Python class"),
        ({"ent_coef": float("nan")}, r"sb3_kwargs\.ent_coef .* finite number, got nan"),
        (
            {"replay_buffer_kwargs": {"gamma": [0.5, float("inf")]}},
            r"sb3_kwargs\.replay_buffer_kwargs\.gamma\[1\] .* finite",
        ),
    ],
)
def test_sb3_kwargs_that_leave_the_run_are_refused_even_without_sb3(kwargs, message, monkeypatch):
    _without_sb3(monkeypatch)
    with pytest.raises(ConfigError, match=message):
        check(single(kind="dqn", sb3_kwargs=kwargs))
    with pytest.raises(ConfigError, match=r"pip install '\.\[deep\]'"):  # when they are fine
        check(single(kind="dqn", sb3_kwargs={"buffer_size": 500}))


def add_new_pins() -> list[str]:
    """Pin the experiments HASHES does not hold yet, after the others; every existing pin
    stays as it is (the seed-17 pins of before the re-deal among them: see the test)."""
    recorded, added = json.loads(HASHES.read_text()), []
    for experiment, runs in run_hashes().items():
        if experiment not in recorded:
            recorded[experiment] = dict(sorted(runs.items()))
            added.append(experiment)
    HASHES.write_text(json.dumps(recorded, indent=0) + "\n")
    return added


if __name__ == "__main__":  # PYTHONPATH=. python tests/harness/test_config.py --add: pin new ones
    if sys.argv[1:] == ["--add"]:
        print("pinned:", ", ".join(add_new_pins()) or "nothing new")
