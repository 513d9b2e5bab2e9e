"""SAC (+HER) and DQN on goal tasks: the recorded steps match GoalVectorEnv's, runs are
stored and repeat bit for bit, bad configs are refused by name."""

import importlib.util
from dataclasses import asdict

import numpy as np
import pytest
from helpers import config, files_of, quiet

from shepherd.agents.deep import DeepSettings
from shepherd.agents.deep_goal import VirtualEpisodes, make_goal_recorder, virtual_length
from shepherd.env.goal.pointmaze import make_goal_env, make_goal_vector_env
from shepherd.harness.compose import compositions
from shepherd.harness.envs import goal_task
from shepherd.harness.kinds.deep import deep_settings
from shepherd.harness.schema import ConfigError, GoalEnvConfig

# a corridor: goal cell, start cell, and a cell that is both, so a push west reaches goals
CORRIDOR = [[1, 1, 1, 1, 1], [1, "g", "r", "c", 1], [1, 1, 1, 1, 1]]
ENV = asdict(GoalEnvConfig(name="pointmass", maze_map=CORRIDOR, episode_steps=40))
LIFELONG = {**ENV, "reset_target": True, "protocol": "lifelong", "episode_steps": None}
TERMINATING = {**ENV, "continuing_task": False}
DQN = DeepSettings("dqn", gamma=0.99)  # what the recorder reads of it: its discrete forces
# small and quick: a few hundred steps, small nets and buffers, learning after 2 episodes
SMALL = (
    "env=pointmass",
    "env.episode_steps=50",
    "experiment=single",
    "seeds=1",
    "steps=300",
    "workers=1",
    "agent.net_arch=[32,32]",
    "agent.sb3_kwargs.learning_starts=100",
    "agent.sb3_kwargs.buffer_size=1000",
    "agent.sb3_kwargs.batch_size=32",
)

# one worker imports torch for these, not both
pytestmark = pytest.mark.xdist_group("deep")


@pytest.mark.parametrize("env", [ENV, LIFELONG, TERMINATING], ids=["episodic", "lifelong", "ends"])
def test_the_recorder_sees_what_goal_vector_env_gives_for_the_seed(env):
    # the same first goal and start for the run's seed (whatever seed sb3 passes), the same
    # episodes after restarts, and the same green, success and reset on every step
    outer, recorder = make_goal_recorder(DQN, goal_task(env), seed=5, steps=200)
    lockstep = make_goal_vector_env(goal_task(env), 1)
    mine, _ = outer.reset(seed=123)
    theirs, _ = lockstep.reset(seed=[5])
    assert all(np.array_equal(mine[k], theirs[k][0]) for k in mine)
    actions = np.random.default_rng(0).choice(5, size=200, p=[0.2, 0.5, 0.1, 0.1, 0.1])
    green, success, reset = [], [], []
    for a in actions:
        mine, _, terminated, truncated, _ = outer.step(a)
        if terminated or truncated:  # as sb3's DummyVecEnv restarts it
            mine, _ = outer.reset()
        theirs, _, _, _, info = lockstep.step(np.array([a]))
        assert all(np.array_equal(mine[k], theirs[k][0]) for k in mine)
        green.append(info["green"][0])
        success.append(info["success"][0])
        reset.append(info["redealt"][0])
    assert np.array_equal(recorder.green, green) and np.array_equal(recorder.success, success)
    assert np.array_equal(recorder.redealt, reset) and not recorder.red.any()
    if env is not LIFELONG:
        assert sum(green) > 0 and sum(reset) > 0  # the test saw goals reached and restarts


def test_virtual_episodes_cut_a_life_for_her_without_resetting_it():
    env = VirtualEpisodes(make_goal_env(goal_task(LIFELONG)), length=3)
    env.reset(seed=1)
    truncated = []
    for _ in range(6):
        obs, _, _, cut, _ = env.step(np.zeros(2, np.float32))
        truncated.append(cut)
        if cut:
            again, _ = env.reset()
            assert all(np.array_equal(obs[k], again[k]) for k in obs)  # the life goes on
    assert truncated == [False, False, True, False, False, True]
    assert virtual_length(goal_task(LIFELONG)) == 300 and virtual_length(goal_task(ENV)) is None


def test_sac_pushes_with_env_force_at_most():
    outer, _ = make_goal_recorder(
        DeepSettings("sac", 0.95), goal_task({**ENV, "force": 0.5}), seed=3, steps=5
    )
    plain = make_goal_env(goal_task(ENV))
    outer.reset()
    plain.reset(seed=3)
    for _ in range(5):
        mine = outer.step(np.ones(2, np.float32))[0]
        theirs = plain.step(np.full(2, 0.5, np.float32))[0]
    assert np.array_equal(mine["observation"], theirs["observation"])


@pytest.mark.slow
def test_her_leaves_no_trace_in_old_specs_and_sac_has_no_epsilon():
    (dqn,) = compositions(config("agent=dqn", "experiment=single"))
    assert "her" not in dqn  # so every stored dqn run keeps its hash
    (sac,) = compositions(config("agent=sac_her", "env=pointmass", "experiment=single"))
    assert sac["her"] is True and "epsilon" not in sac and sac["net_arch"] == [256, 256, 256]
    (maze,) = compositions(config("agent=dqn_maze", "env=pointmass", "experiment=single"))
    assert maze["kind"] == "dqn" and maze["her"] is True
    # a {kind: sac} composition starts from the sac_her preset
    (kind,) = compositions(
        config("env=pointmass", "experiment=single", "experiment.compositions=[{kind: sac}]")
    )
    assert kind["her"] is True and kind["gamma"] == 0.95


@pytest.mark.parametrize(
    "overrides,match",
    [
        (("agent=sac_her",), r"agent.kind sac .* runs on env.name=pointmaze or pointmass only"),
        (("agent=dqn", "agent.her=true"), r"agent.her .* needs a goal task"),
        (("agent=ppo", "env=pointmass", "agent.her=true"), r"agent.her .* ppo is on-policy"),
        (
            ("agent=sac_her", "env=pointmass", "agent.sb3_kwargs.learning_starts=100"),
            r"learning_starts .* at least the episode length 300",
        ),
        (
            ("agent=sac_her", "env=pointmass", "+agent.sb3_kwargs.exploration_fraction=0.1"),
            r"\['exploration_fraction'\] are not SAC arguments.*tau",
        ),
        (
            (
                "agent=sac_her",
                "env=pointmass",
                "+agent.sb3_kwargs.replay_buffer_kwargs.goal_selection_strategy=best",
            ),
            r"goal_selection_strategy .* one of future, final, episode; got 'best'",
        ),
        (
            (
                "agent=dqn_maze",
                "env=pointmass",
                "+agent.sb3_kwargs.replay_buffer_kwargs.n_sampled_goal=0",
            ),
            r"n_sampled_goal .* integer >= 1",
        ),
        (
            ("agent=dqn_maze", "env=pointmass", "+agent.sb3_kwargs.replay_buffer_kwargs.nope=1"),
            r"\['nope'\] are not HerReplayBuffer arguments",
        ),
    ],
)
def test_bad_goal_task_deep_configs_are_refused_by_name(overrides, match):
    with pytest.raises(ConfigError, match=match):
        config("experiment=single", *overrides)


# the rest needs the deep extra: found, not imported (importing torch here cost every
# xdist worker ~4 s of collection; the worker that runs the deep tests imports it)
if importlib.util.find_spec("stable_baselines3") is None:
    pytest.skip("needs the deep extra (stable-baselines3)", allow_module_level=True)

from shepherd.agents.deep_goal import run_goal  # noqa: E402
from shepherd.harness.store import read_results  # noqa: E402
from shepherd.harness.sweep import run_sweep  # noqa: E402


@pytest.mark.parametrize("preset", ["sac_her", "dqn_maze"])
@pytest.mark.slow
def test_a_goal_run_is_stored_with_success_and_repeats_bit_for_bit(preset, tmp_path):
    outs = []
    for name in ("a", "b"):
        cfg = config(f"agent={preset}", *SMALL)
        outcome = run_sweep(cfg, tmp_path / name, echo=quiet)
        assert not outcome.failed and len(outcome.finished) == 1
        outs.append(files_of(tmp_path / name))
    assert outs[0] == outs[1] and len(outs[0]) == 1
    frame = read_results(tmp_path / "a")
    assert len(frame) == 300 and "success" in frame.columns
    assert frame.reset.sum() == 300 // 50  # every 50-step episode's last step
    assert (frame.reward == frame.success).all()  # sparse: 1 while inside the goal region


@pytest.mark.slow
def test_ppo_acts_with_the_discrete_pushes_on_a_goal_task():
    (spec,) = compositions(
        config("agent=ppo", "env=pointmass", "experiment=single", "agent.net_arch=[16]")
    )
    run = run_goal(
        deep_settings(spec), goal_task({**ENV, "maze": "UMaze"}), seed=1, steps=300
    )  # stopped mid-rollout
    assert run.t == 300 and run.redealt.sum() == 300 // 40


@pytest.mark.slow
def test_sac_her_trains_through_one_life():
    # lifelong: no restart is recorded; HER's virtual episodes let it sample past step 300
    cfg = config(
        "agent=sac_her",
        "env=pointmaze_lifelong",
        "env.name=pointmass",
        "agent.net_arch=[16]",
        "agent.sb3_kwargs.learning_starts=300",
        "agent.sb3_kwargs.buffer_size=1000",
        "agent.sb3_kwargs.batch_size=16",
        "experiment=single",
    )
    (spec,) = compositions(cfg)
    run = run_goal(deep_settings(spec), goal_task(cfg["env"]), seed=2, steps=400)
    assert run.t == 400 and not run.redealt.any()


@pytest.mark.slow
def test_sac_her_runs_on_mujoco_pointmaze():
    pytest.importorskip("gymnasium_robotics")
    cfg = config(
        "agent=sac_her",
        "env=pointmaze",
        "env.episode_steps=100",
        "agent.net_arch=[32,32]",
        "agent.sb3_kwargs.learning_starts=100",
        "agent.sb3_kwargs.buffer_size=1000",
        "experiment=single",
    )
    (spec,) = compositions(cfg)
    run = run_goal(deep_settings(spec), goal_task(cfg["env"]), seed=0, steps=300)
    assert run.t == 300 and run.redealt.sum() == 3 and len(run.success) == 300


@pytest.mark.parametrize(
    "realtime,base,schedule",
    [
        ("sac_her_realtime", "sac_her", {"train_freq": 10, "gradient_steps": 1}),
        (
            "dqn_maze_realtime",
            "dqn_maze",
            {"train_freq": 3, "gradient_steps": 1, "target_update_interval": 3},
        ),
    ],
)
def test_a_real_time_preset_is_its_base_but_for_the_update_schedule(realtime, base, schedule):
    # a preset is one file, so the real-time one restates its base: it must follow every
    # change to it, differing only in how often it trains (its comment says why)
    from omegaconf import OmegaConf
    from shepherd.conf import CONF_DIR

    def load(name):
        return OmegaConf.to_container(OmegaConf.load(CONF_DIR / "agent" / f"{name}.yaml"))

    fast, slow = load(realtime), load(base)
    assert {k: v for k, v in fast.items() if k != "sb3_kwargs"} == {
        k: v for k, v in slow.items() if k != "sb3_kwargs"
    }
    assert fast["sb3_kwargs"] == {**slow["sb3_kwargs"], **schedule}
    assert all(
        slow["sb3_kwargs"].get(key, 1) != value for key, value in schedule.items() if value != 1
    )
