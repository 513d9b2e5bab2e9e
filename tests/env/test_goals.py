"""Goal tasks: the point-mass maze, GoalVectorEnv's events and view, maze geometry, and
PointMaze itself (MuJoCo) where gymnasium-robotics is installed."""

import importlib.util
from dataclasses import asdict

import numpy as np
import pytest

from shepherd.env.goal import GoalTask
from shepherd.env.goal.mazes import MAZES, MazeGeometry, resolve_map
from shepherd.env.goal.pointmass import BALL_RADIUS, PointMassMaze
from shepherd.env.goal.pointmaze import arena_of, make_goal_vector_env
from shepherd.env.goal.vector import GOAL_RADIUS, GoalVectorEnv, PointArena, forces
from shepherd.harness.envs import episode_steps, goal_task
from shepherd.harness.schema import GoalEnvConfig

HAS_ROBOTICS = importlib.util.find_spec("gymnasium_robotics") is not None


def goal_config(name="pointmass", **changes) -> dict:
    return asdict(GoalEnvConfig(name=name, **changes))


def lifelong(name="pointmass", **changes) -> dict:
    return goal_config(name, protocol="lifelong", reset_target=True, **changes)


def test_forces_follow_the_thrust_table():
    push = forces(np.array([0, 1, 2, 3, 4]), 2, 0.5)
    assert push.tolist() == [[0, -0.5], [-0.5, 0], [0.5, 0], [0, 0.5], [0, 0]]


def test_arena_answers_what_agents_ask_of_rules():
    arena, maze = arena_of(goal_task(goal_config(maze="Medium")))
    assert arena.size == (8.0, 8.0) and arena.dims == 2 and arena.num_actions == 5
    assert arena.player_max.tolist() == [8.0, 8.0] and arena.maze is maze
    assert arena.action_names[-1] == "noop"
    assert PointArena((3.0,), 1.0).num_actions == 3


def test_geometry_round_trips_cells_and_finds_paths():
    maze = MazeGeometry(MAZES["UMaze"])
    assert maze.low.tolist() == [-2.5, -2.5] and maze.high.tolist() == [2.5, 2.5]
    cells = np.argwhere(~maze.walls)
    assert (maze.cell_of(maze.cell_centre(cells)) == cells).all()
    # row 1 col 1 (top left) to row 3 col 1 (bottom left) goes round the U: 6 cells
    assert maze.distances_to((3, 1))[1, 1] == 6
    assert maze.distances_to((3, 1))[0, 0] == -1  # a wall


@pytest.mark.parametrize(
    "bad, message",
    [
        ([[1, 1], [1, 1]], "3 x 3 to 50 x 50 cells, got 2 x 2"),
        ([[1] * 51] * 3, "got 3 x 51"),
        ([[1, 1, 1], [1, 0, 1], [1, 1]], "one length"),
        ([[1, 1, 1], [1, 0, 0], [1, 1, 1]], "walls"),
        ([[1, 1, 1], [1, 0, 1], [1, 1, 1]], "two free cells"),
        ([[1, 1, 1, 1], [1, 0, 7, 1], [1, 1, 1, 1]], "7"),
        ([[1, 1, 1, 1], [1, 0, True, 1], [1, 1, 1, 1]], "True"),
        ("UMaze", "list of rows"),
        ([[1, 1, 1, 1], [1, "c", 0, 1], [1, 1, 1, 1]], "a start cell other than each goal"),
        # corners touch, paths do not: a start diagonal to the goal cannot reach it
        ([[1, 1, 1, 1], [1, "g", 1, 1], [1, 1, 0, 1], [1, 1, 1, 1]], "no start cell reaches"),
        ([[1, 1, 1, 1, 1], [1, "g", 1, 0, 1], [1, 1, 1, 0, 1], [1, 1, 1, 1, 1]], "no start"),
        ([[1, 1, 1, 1, 1], [1, "g", 1, "r", 1], [1, 0, 1, 0, 1], [1, 1, 1, 1, 1]], "no start"),
        ([[1, 1, 1, 1, 1], [1, "c", 1, "c", 1], [1, 0, 1, 0, 1], [1, 1, 1, 1, 1]], "no start"),
        ([[1, 1, 1, 1], [1, "g", 0, 1], [1, 1, 0, 1], [1, 1, 1, 1]], None),
        ([[1, 1, 1, 1, 1], [1, "c", 1, "c", 1], [1, 0, 0, 0, 1], [1, 1, 1, 1, 1]], None),
        ([[1, 1, 1, 1, 1], [1, "g", 1, "r", 1], [1, "r", 1, 0, 1], [1, 1, 1, 1, 1]], None),
    ],
)
def test_bad_maps_are_named(bad, message):
    if message is None:  # a valid map
        resolve_map("UMaze", bad)
        return
    with pytest.raises(ValueError, match=message):
        resolve_map("UMaze", bad)


def test_marked_cells_are_drawn_from_as_pointmaze_draws():
    maze = MazeGeometry([[1, 1, 1, 1, 1], [1, "g", 0, "r", 1], [1, "c", 0, 0, 1], [1, 1, 1, 1, 1]])
    assert maze.goal_cells.tolist() == [[1, 1], [2, 1]]  # the g cells, then the c cells
    assert maze.start_cells.tolist() == [[1, 3], [2, 1]]
    only_goals = MazeGeometry([[1, 1, 1, 1], [1, "g", 0, 1], [1, 0, 1, 1], [1, 1, 1, 1]])
    assert only_goals.start_cells.tolist() == [[1, 2], [2, 1]]  # the 0 cells


def test_unknown_maze_names_the_allowed_ones():
    with pytest.raises(ValueError, match="UMaze, Open, Medium, Large; got 'Umaze'"):
        resolve_map("Umaze")


def test_episode_lengths_follow_the_protocol():
    assert episode_steps(goal_config()) == 300
    assert episode_steps(goal_config(maze="Medium")) == 600
    assert episode_steps(goal_config(episode_steps=50)) == 50
    assert episode_steps(lifelong()) is None
    assert episode_steps(goal_config(maze_map=MAZES["Medium"])) == 300


def test_goal_task_is_the_config_in_typed_fields():
    task = goal_task(lifelong(maze="Medium", force=0.5, brake=True))
    assert (task.engine, task.maze_map, task.episode_steps) == ("pointmass", MAZES["Medium"], None)
    assert task.lifelong and task.standard_steps == 600 and task.force == 0.5 and task.brake
    assert goal_task(goal_config()).episode_steps == 300 and not goal_task(goal_config()).lifelong
    with pytest.raises(ValueError, match="engine must be one of .*got 'maze'"):
        GoalTask("maze", MAZES["UMaze"])


def test_point_mass_never_enters_a_wall_and_keeps_the_speed_limit():
    env = PointMassMaze(MAZES["Medium"])
    env.reset(seed=3)
    rng = np.random.default_rng(0)
    walls = env.maze.cell_centre(np.argwhere(env.maze.walls))
    for _ in range(3000):
        env.step(rng.uniform(-1, 1, 2))
        gap = np.abs(env.position - walls) - 0.5  # per axis, outside a wall cell's square
        outside = np.linalg.norm(np.maximum(gap, 0.0), axis=1)
        assert outside.min() >= BALL_RADIUS - 1e-12
        assert np.abs(env.velocity).max() <= 5.0 + 0.25  # clipped, then one step of push


def test_point_mass_scores_as_pointmaze_does():
    env = PointMassMaze(continuing_task=False)
    env.reset(seed=0)
    env.position = env.goal + [GOAL_RADIUS * 0.5, 0]
    obs, reward, terminated, truncated, info = env.step(np.zeros(2))
    assert reward == 1.0 and terminated and info["success"] and not truncated
    env = PointMassMaze(reward_type="dense", reset_target=True, max_episode_steps=2)
    env.reset(seed=0)
    goal = env.goal.copy()
    env.position = goal.copy()
    obs, reward, terminated, truncated, info = env.step(np.zeros(2))
    assert reward == pytest.approx(1.0) and info["success"] and not terminated
    assert (obs["desired_goal"] == goal).all()  # the goal stepped on; a new one drawn after
    assert np.linalg.norm(env.goal - env.position) > GOAL_RADIUS
    assert env.step(np.zeros(2))[3]  # truncated at max_episode_steps


def test_events_count_entries_into_the_goal_region_and_restarts():
    env = make_goal_vector_env(goal_task(goal_config(episode_steps=40)), 2)
    obs, info = env.reset(seed=[5, 6])
    single = env.envs[0].unwrapped
    greens, resets = np.zeros(2, int), np.zeros(2, int)
    for t in range(120):
        if t in (10, 11, 12, 30):  # put run 0 on its goal: one entry, held, left, entered
            single.position = single.goal.copy()
        if t == 20:
            single.position = single.goal + 2.0
        obs, reward, terminated, truncated, info = env.step(np.array([4, 4]))
        greens += info["green"]
        resets += info["redealt"]
        assert (info["red"] == 0).all()
        if t in (10, 11, 12):
            assert info["success"][0] and reward[0] == 1.0
    assert greens.tolist() == [2, 0]  # steps 10 and 30: entering counts, staying does not
    assert resets.tolist() == [3, 3]  # steps 39, 79, 119


def test_view_shifts_the_box_to_the_origin_and_one_goal_is_good():
    env = make_goal_vector_env(goal_task(goal_config(maze="Medium")), 3)
    obs, _ = env.reset(seed=[0, 1, 2])
    view = env.view(obs)
    assert view.point.shape == (3, 2) and view.goals.shape == (3, 1, 2)
    assert view.good.all() and view.good.shape == (3, 1)
    assert np.allclose(view.point, obs["observation"][:, :2] + 4.0)
    assert (view.point > 0).all() and (view.point < 8).all()


def test_a_run_is_the_same_alone_or_in_a_batch():
    def play(seeds, steps=200):
        env = make_goal_vector_env(goal_task(goal_config(episode_steps=64)), len(seeds))
        obs, _ = env.reset(seed=seeds)
        rng = np.random.default_rng(1)
        for _ in range(steps):
            obs, *_ = env.step(rng.integers(0, 5, len(seeds)).repeat(1))
        return obs["observation"]

    batched = play([7, 8, 9])
    assert np.array_equal(play([7, 8, 9]), batched)  # same seeds, same trajectory
    alone = make_goal_vector_env(goal_task(goal_config()), 1)
    first, _ = alone.reset(seed=[8])
    together, _ = make_goal_vector_env(goal_task(goal_config()), 3).reset(seed=[7, 8, 9])
    assert np.array_equal(first["observation"][0], together["observation"][1])


@pytest.mark.skipif(not HAS_ROBOTICS, reason="needs the maze extra (gymnasium-robotics)")
@pytest.mark.parametrize(
    "maze, maze_map",
    [
        ("UMaze", None),
        ("Medium", None),
        ("UMaze", [[1, 1, 1, 1, 1], [1, "g", 0, "r", 1], [1, "c", 0, 0, 1], [1, 1, 1, 1, 1]]),
    ],
)
def test_point_mass_draws_goals_and_starts_as_pointmaze_does(maze, maze_map):
    """The stand-in and MuJoCo's PointMaze take the same draws from the same seed: the
    same first goal and start, marked cells included."""
    for seed in range(5):
        mass, _ = make_goal_vector_env(goal_task(lifelong(maze=maze, maze_map=maze_map)), 1).reset(
            seed=[seed]
        )
        real = lifelong("pointmaze", maze=maze, maze_map=maze_map)
        mujoco, _ = make_goal_vector_env(goal_task(real), 1).reset(seed=[seed])
        for key in ("observation", "desired_goal"):
            assert np.array_equal(mass[key], mujoco[key])


@pytest.mark.skipif(not HAS_ROBOTICS, reason="needs the maze extra (gymnasium-robotics)")
def test_pointmaze_runs_through_goal_vector_env():
    env = make_goal_vector_env(goal_task(goal_config("pointmaze", episode_steps=50)), 2)
    obs, _ = env.reset(seed=[0, 1])
    assert set(obs) == {"observation", "achieved_goal", "desired_goal"}
    resets = 0
    for _ in range(100):
        obs, reward, terminated, truncated, info = env.step(np.array([2, 0]))
        resets += info["redealt"].sum()
        assert info["success"].dtype == bool and info["green"].dtype == np.int8
    assert resets == 4
    assert isinstance(env, GoalVectorEnv) and env.view(obs).point.shape == (2, 2)
