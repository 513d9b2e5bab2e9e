"""Goal tasks through the harness: their config, checks, run identity and stored columns
(env=pointmass: no MuJoCo needed)."""

import importlib.util

import pyarrow.parquet as pq
import pytest
from hydra.errors import ConfigCompositionException, HydraException

from shepherd.harness.identity import run_hash
from shepherd.harness.schema import ConfigError
from shepherd.harness.store import GOAL_SCHEMA, SCHEMA, read_results
from shepherd.harness.sweep import run_sweep
from tests.helpers import composed, config, files_of, quiet, shepherd_run, working_dir

HAS_ROBOTICS = importlib.util.find_spec("gymnasium_robotics") is not None
HAS_SB3 = importlib.util.find_spec("stable_baselines3") is not None
SMALL = ("env=pointmass", "steps=700", "seeds=2", "report=false", "workers=1")
COMPS = (
    "experiment.compositions=[{kind: shepherd, resolutions: [5], shared: false}, {kind: random}]"
)


def test_a_goal_env_carries_its_own_keys_only():
    # composed, not checked: the check of env=pointmaze needs the maze extra
    env = composed("env=pointmaze", "experiment=single")["env"]
    assert env == dict(
        name="pointmaze",
        maze="UMaze",
        maze_map=None,
        reward_type="sparse",
        continuing_task=True,
        reset_target=False,
        protocol="episodic",
        episode_steps=None,
        force=1.0,
        brake=False,
        events=[],
    )
    lifelong = composed("env=pointmaze_lifelong", "env.maze=Medium", "experiment=single")["env"]
    assert lifelong["protocol"] == "lifelong" and lifelong["reset_target"]
    assert "maze" not in config()["env"] and config()["env"]["num_creeps"] == 8
    with pytest.raises(ConfigCompositionException):
        composed("env=pointmaze", "env.num_creeps=3", "experiment=single")  # WaterWorld's key


@pytest.mark.parametrize(
    "overrides, message",
    [
        (["env.maze=Umaze"], "env.maze: maze must be one of UMaze, Open, Medium, Large"),
        (["env.maze_map=[[1,1,1],[1,0,1],[1,1,1]]"], "env.maze_map: maze_map needs at least two"),
        (  # the goal's room is walled off from the starts'
            ["env.maze_map=[[1,1,1,1,1],[1,g,1,r,1],[1,1,1,0,1],[1,1,1,1,1]]"],
            "env.maze_map: maze_map: no start cell reaches a goal cell through free cells",
        ),
        (["env.protocol=forever"], "env.protocol must be one of episodic, lifelong"),
        (["env.protocol=lifelong"], "needs continuing_task=true, reset_target=true"),
        (["env.force=2.0"], "env.force must be in (0, 1]"),
        (["env.episode_steps=0"], "env.episode_steps must be an integer >= 1 or null"),
        (["env.reward_type=shaped"], "env.reward_type must be one of sparse, dense"),
        (["agent=greedy"], "agent.kind greedy (composition greedy) plays WaterWorld only"),
        (["agent=monolithic"], "plays WaterWorld only; on env.name=pointmass use one of"),
        (["agent.hold=0"], "agent.hold (composition N7) must be"),
    ],
)
def test_bad_goal_task_values_are_named(overrides, message):
    with pytest.raises(ConfigError) as err:
        config("env=pointmass", "experiment=single", *overrides)
    assert message in str(err.value)


def test_pointmaze_without_the_extra_names_the_install_command(monkeypatch):
    from shepherd.env.goal import pointmaze

    monkeypatch.setattr(pointmaze, "robotics_installed", lambda: False)
    with pytest.raises(ConfigError, match=r"pip install 'shepherd-rl\[maze\]'"):
        config("env=pointmaze", "experiment=single")
    config("env=pointmass", "experiment=single")  # the stand-in needs nothing more


def test_the_scripted_controller_needs_a_maze():
    with pytest.raises(ConfigError, match="scripted .* is a maze controller: it needs env.name"):
        config("experiment=single", "agent=scripted")


def test_goal_task_hashes_follow_the_task_and_not_its_reading():
    spec = {"kind": "random", "name": "random"}
    umaze = config("env=pointmass", "experiment=single")["env"]
    medium = config("env=pointmass", "env.maze=Medium", "experiment=single")
    assert run_hash(umaze, spec, 100, 0) != run_hash(medium["env"], spec, 100, 0)
    assert run_hash(umaze, spec, 100, 0) == run_hash(dict(umaze), spec, 100, 0)
    assert run_hash(umaze, spec, 100, 0) != run_hash({**umaze, "name": "pointmaze"}, spec, 100, 0)


@pytest.mark.slow
def test_a_goal_run_stores_success_and_repeats_byte_for_byte(tmp_path):
    cfg = config(*SMALL, COMPS)
    run_sweep(cfg, tmp_path / "a", echo=quiet)
    run_sweep(config(*SMALL, COMPS, "batch_size=1"), tmp_path / "b", echo=quiet)
    first = files_of(tmp_path / "a")
    assert len(first) == 4 and first == files_of(tmp_path / "b")  # batched or alone
    path = next((tmp_path / "a").glob("runs/agent=N5/seed=0/steps.parquet"))
    table = pq.read_table(path)
    assert table.schema == GOAL_SCHEMA and table.num_rows == 700
    resets = table.column("reset").to_numpy()
    assert resets.sum() == 2 and resets[299] and resets[599]  # UMaze's 300-step episodes
    assert (table.column("red").to_numpy() == 0).all()
    frame = read_results(tmp_path / "a")
    assert list(frame.columns) == ["agent", "seed"] + GOAL_SCHEMA.names
    assert set(GOAL_SCHEMA.names) - set(SCHEMA.names) == {"success"}


@pytest.mark.slow
def test_a_user_map_runs_from_the_command_line(tmp_path):
    result = shepherd_run(
        "env=pointmass",
        "env.maze_map=[[1,1,1,1],[1,0,0,1],[1,0,'g',1],[1,1,1,1]]",
        "env.episode_steps=50",
        "experiment=single",
        "agent.hold=5",
        "seeds=1",
        "steps=120",
        "report=false",
        cwd=tmp_path,
    )
    assert result.returncode == 0, result.stderr
    assert len(list(tmp_path.glob("outputs/single/runs/*/*/steps.parquet"))) == 1


def test_a_wrong_env_key_is_refused_naming_it(tmp_path):
    # Hydra refuses it (shepherd-run exits 2 with it in one line, as with any bad override)
    with working_dir(tmp_path), pytest.raises(HydraException, match="num_creeps"):
        composed("env=pointmaze", "env.num_creeps=3")
    assert not list(tmp_path.iterdir())


@pytest.mark.slow
@pytest.mark.skipif(
    not (HAS_ROBOTICS and HAS_SB3), reason="needs the maze and deep extras (MuJoCo, sb3)"
)
def test_maze_quick_runs_every_agent_on_mujoco(tmp_path):
    # one seed of 1,200 steps, not maze_quick's two of 1,500: four episodes, 200 updates
    # of SAC+HER (the seeds' streams are the store's, tested on the cheaper agents)
    result = shepherd_run("experiment=maze/maze_quick", "seeds=1", "steps=1200", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    out = tmp_path / "outputs" / "maze_quick"
    frame = read_results(out)
    assert frame.groupby("agent").seed.nunique().to_dict() == {
        name: 1 for name in ("N10", "multi_5_10", "random", "scripted", "sac_her", "dqn_her")
    }
    assert len(frame) == 6 * 1200 and frame.reset.sum() == 6 * 4  # 300-step episodes
    scripted = frame[frame.agent == "scripted"]
    assert scripted.success[scripted.reset].mean() >= 0.8  # it ends its episodes on the goal
    report = (out / "report" / "report.md").read_text()
    assert "success" in report and (out / "report" / "success_rate.png").exists()
