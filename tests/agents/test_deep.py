"""DQN and PPO through the harness: configs, the recorded steps, repeatability, bad input."""

import importlib.util
import sys

import numpy as np
import pytest
from helpers import config, files_of, quiet, refused

from shepherd.agents.deep import DEEP_KEYS, DEEP_SPEC_KEYS
from shepherd.harness.compose import compositions
from shepherd.harness.identity import run_hash
from shepherd.harness.schema import ConfigError

ENV = dict(
    name="waterworld",
    width=48,
    height=48,
    num_creeps=8,
    fps=30,
    collision="round",
    tick_reward=0.0,
    win_reward=5.0,
)

# one worker imports torch for these, not both
pytestmark = pytest.mark.xdist_group("deep")


@pytest.mark.slow
def test_each_family_of_kinds_hashes_only_its_own_keys():
    # deep-only keys stay out of tabular specs and tabular keys out of deep ones: tuning one
    # family must not make every stored run of the other look like another config
    plain = compositions(config("experiment=quick"))
    tweaked = compositions(
        config(
            "experiment=quick",
            "agent.learning_rate=0.5",
            "agent.net_arch=[3]",
            "+agent.sb3_kwargs.n_steps=64",
        )
    )
    assert plain == tweaked and not any(set(DEEP_KEYS) & set(s) for s in plain)
    (dqn,) = compositions(config("agent=dqn", "experiment=single"))
    (again,) = compositions(
        config(
            "agent=dqn",
            "experiment=single",
            "agent.alpha=0.9",
            "agent.velocity_bins=5",
            "agent.red_weight=-3",
        )
    )
    # her false and observation raw leave no trace (kinds.UNSET)
    assert dqn == again and set(dqn) == set(DEEP_SPEC_KEYS) - {"her", "observation"}
    env = config()["env"]
    assert run_hash(env, plain[0], 100, 3) == run_hash(env, tweaked[0], 100, 3)


@pytest.mark.slow
def test_the_raw_observation_leaves_no_trace_and_the_others_enter_the_hash():
    # observation raw is the deep runs' old behaviour: their stored hashes stay
    env = config()["env"]
    specs = {
        o: compositions(config("agent=dqn", "experiment=single", f"agent.observation={o}"))[0]
        for o in ("raw", "egocentric", "egocentric_velocity")
    }
    (plain,) = compositions(config("agent=dqn", "experiment=single"))
    assert specs["raw"] == plain and "observation" not in plain
    assert specs["egocentric"] == {**plain, "observation": "egocentric"}
    hashes = {run_hash(env, spec, 100, 0) for spec in specs.values()}
    assert len(hashes) == 3


def test_goal_tasks_refuse_an_egocentric_observation():
    # the rule: the encoding is WaterWorld's creeps; a goal task takes raw only, refused
    with pytest.raises(
        ConfigError, match="agent.observation egocentric .* set agent.observation=raw"
    ):
        config(
            "agent=dqn_maze", "env=pointmass", "experiment=single", "agent.observation=egocentric"
        )
    config("agent=dqn_maze", "env=pointmass", "experiment=single", "agent.observation=raw")


def _without_sb3(monkeypatch):
    monkeypatch.setitem(sys.modules, "stable_baselines3", None)  # import now raises


def test_a_missing_extra_is_a_config_error_naming_the_install(monkeypatch):
    _without_sb3(monkeypatch)
    with pytest.raises(ConfigError, match=r"pip install '\.\[deep\]'"):
        config("agent.kind=dqn", "experiment=single")
    config("experiment=quick")  # the other kinds do not need it


def test_cli_without_the_extra_exits_2_before_running(tmp_path, monkeypatch):
    _without_sb3(monkeypatch)
    out = tmp_path / "o"
    message = refused("experiment=paper/paper_vs_deep", "steps=50", f"out={out}", cwd=tmp_path)
    assert "pip install '.[deep]'" in message
    assert not out.exists()


# the rest needs the deep extra: found, not imported (importing torch here cost every
# xdist worker ~4 s of collection; the worker that runs the deep tests imports it)
if importlib.util.find_spec("stable_baselines3") is None:
    pytest.skip("needs the deep extra (stable-baselines3)", allow_module_level=True)

from shepherd.agents.deep import DeepSettings, Recorder, learner_seed, run_one  # noqa: E402
from shepherd.env.waterworld.envs import WaterWorld  # noqa: E402
from shepherd.harness.envs import rules_of  # noqa: E402
from shepherd.harness.store import read_results  # noqa: E402
from shepherd.harness.sweep import run_sweep  # noqa: E402


@pytest.mark.slow
def test_experiment_and_agent_groups_compose():
    cfg = config("experiment=paper/paper_vs_deep")
    names = ["multi_3_7_23", "multi_tuned", "dqn", "ppo", "dqn_tuned", "ppo_tuned"]
    assert [c["name"] for c in compositions(cfg)] == names
    assert (cfg["seeds"], cfg["steps"]) == (10, 150000)
    assert cfg["experiment"]["reach"] == {
        "reference": "multi_3_7_23",
        "step": 50000,
        "window": 10000,
        "success": None,  # the goal tasks' bars, off
        "goals": None,
    }
    keys = ("gamma", "red_weight", "velocity_bins", "shared")
    plain = compositions(cfg)[0]
    default = compositions(config("agent=plain"))[0]
    assert {k: plain[k] for k in keys} == {k: default[k] for k in keys}
    # the tuned Multi-Shepherd, spelled out, is conf/agent/multi_3_7_23.yaml's
    (default,) = compositions(config("agent=multi_3_7_23", "experiment=single"))
    tuned = compositions(cfg)[1]
    assert {k: tuned.get(k) for k in set(default) - {"name"}} == {
        k: v for k, v in default.items() if k != "name"
    }
    for kind in ("dqn", "ppo"):
        (spec,) = compositions(config(f"agent={kind}", "experiment=single"))
        assert spec["kind"] == kind and spec["gamma"] == 0.99 and spec["net_arch"] == [64, 64]


@pytest.mark.parametrize(
    "override,match",
    [
        ("agent.learning_rate=-1", "agent.learning_rate .* positive"),
        ("agent.net_arch=[64,0]", "agent.net_arch .* positive layer widths"),
        ("+agent.sb3_kwargs.nosuch=1", r"\['nosuch'\] are not DQN arguments.*buffer_size"),
        ("+agent.sb3_kwargs.seed=1", r"\['seed'\] are not DQN arguments"),  # shepherd owns seeds
        ("env=ple", "runs on env.name=waterworld, pointmaze or pointmass only"),
        (
            "agent.observation=ego",
            r"agent.observation \(composition dqn\) must be one of raw, egocentric, "
            "egocentric_velocity; got 'ego'",
        ),
    ],
)
def test_bad_deep_values_are_refused_by_name(override, match):
    with pytest.raises(ConfigError, match=match):
        config("agent=dqn", "experiment=single", override)


def test_recorder_deals_the_game_seed_whatever_sb3_asks():
    recorder = Recorder(WaterWorld(num_creeps=8, continuous=True), game_seed=7, steps=3)
    obs, _ = recorder.reset(seed=learner_seed(7))
    assert np.array_equal(obs, WaterWorld(num_creeps=8).reset(seed=7)[0])
    assert learner_seed(7) != 7 and learner_seed(7) != learner_seed(8)
    with pytest.raises(RuntimeError, match="dealt once"):
        recorder.reset()


@pytest.mark.parametrize("kind", ["dqn", "ppo"])
@pytest.mark.slow
def test_a_run_records_exactly_its_steps_and_their_catches(kind):
    settings = DeepSettings(kind, gamma=0.99, epsilon=0.05, net_arch=(16,))
    run = run_one(
        settings, rules_of(ENV), seed=3, steps=1500
    )  # PPO would roll out 2,048 steps unstopped
    assert run.t == 1500
    # every reward is the step's catches plus the win bonus on a re-deal (8 creeps, 0 tick)
    assert np.array_equal(run.reward, run.green - run.red + 5.0 * run.redealt)
    assert run.green.sum() + run.red.sum() > 0


@pytest.mark.parametrize("kind", ["dqn", "ppo"])
@pytest.mark.slow
def test_a_run_writes_nothing_outside_its_folder(kind, tmp_path, monkeypatch):
    import tempfile

    # sb3's default logger makes $SB3_LOGDIR or $TMPDIR/SB3-<time> at every learn()
    monkeypatch.delenv("SB3_LOGDIR", raising=False)
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    settings = DeepSettings(kind, gamma=0.99, epsilon=0.05, net_arch=(8,))
    assert run_one(settings, rules_of(ENV), seed=0, steps=200).t == 200
    # torch's own compile cache (torchinductor_<user>) lands in $TMPDIR when this is the
    # first run of the process; it is torch's, shared by every torch program, not a run's
    assert not [p for p in tmp_path.iterdir() if not p.name.startswith("torchinductor_")]


@pytest.mark.parametrize("kind", ["dqn", "ppo"])
@pytest.mark.slow
def test_an_egocentric_run_trains_and_repeats_bit_for_bit(kind, tmp_path):
    # a few hundred steps with updates (DQN learning from step 100, PPO rollouts of 128)
    # through the harness: composition -> spec -> run_deep -> the egocentric wrapper
    learn = "learning_starts=100" if kind == "dqn" else "n_steps=128"
    cfg = config(
        f"agent={kind}",
        "experiment=single",
        "agent.observation=egocentric_velocity",
        "agent.net_arch=[16]",
        f"+agent.sb3_kwargs.{learn}",
        "seeds=1",
        "steps=400",
        "workers=1",
        "report=false",
    )
    outs = []
    for name in ("a", "b"):
        assert not run_sweep(cfg, tmp_path / name, echo=quiet).failed
        outs.append(files_of(tmp_path / name))
    assert outs[0] == outs[1] and len(outs[0]) == 1
    raw = {**cfg, "agent": {**cfg["agent"], "observation": "raw"}}
    assert not run_sweep(raw, tmp_path / "raw", echo=quiet).failed
    (steps,) = outs[0].values()
    assert steps != next(iter(files_of(tmp_path / "raw").values()))  # it saw another world


def test_the_deep_runs_see_the_observation_asked_for():
    from shepherd.agents.deep import observed_env
    from shepherd.env.waterworld.rules import Rules

    rules = Rules(num_creeps=8)
    for observation, size in (("raw", 28), ("egocentric", 28), ("egocentric_velocity", 44)):
        recorder = Recorder(WaterWorld(num_creeps=8, continuous=True), game_seed=1, steps=5)
        venv = observed_env(DeepSettings("dqn", 0.99, observation=observation), recorder, rules)
        assert venv.observation_space.shape == (size,)
        normalised = type(venv).__name__ == "VecNormalize"
        assert normalised == (observation == "raw")  # the encodings are scaled already
        obs = venv.reset()
        if observation != "raw":
            assert obs.dtype == np.float32 and np.all(np.abs(obs) <= 1.0)


@pytest.mark.slow
def test_a_sweep_stores_deep_runs_and_repeats_them_bit_for_bit(tmp_path):
    outs = []
    for name in ("a", "b"):
        cfg = config(
            "experiment=paper/paper_vs_deep",
            "seeds=2",
            "steps=1200",
            "workers=1",
            "agent.net_arch=[16]",
        )
        outcome = run_sweep(cfg, tmp_path / name, echo=quiet)
        assert not outcome.failed and len(outcome.finished) == 12
        outs.append(files_of(tmp_path / name))
    assert outs[0] == outs[1] and len(outs[0]) == 12
    frame = read_results(tmp_path / "a")
    assert len(frame) == 12 * 1200
    dqn = frame[frame.agent == "dqn"]
    assert not np.array_equal(dqn[dqn.seed == 0].reward, dqn[dqn.seed == 1].reward)
