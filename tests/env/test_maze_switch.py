"""Switching a goal task's maze map mid-run (shepherd.env.goal.pointmaze.switch_map and
GoalVectorEnv.switch_map), on the point-mass stand-in and on MuJoCo's PointMaze.

UMaze's cells, (row, col) -> centre (x, y) = (col - 2, 2 - row):

    row 0   1 1 1 1 1
    row 1   1 0 0 0 1      (1, 1) is at (-1, 1)
    row 2   1 1 1 0 1      (2, 1) at (-1, 0): the wall the U bends round
    row 3   1 0 0 0 1      (3, 1) at (-1, -1), (3, 3) at (1, -1)
    row 4   1 1 1 1 1
"""

import hashlib
import os
from dataclasses import asdict

import numpy as np
import pytest

from shepherd.agents.baselines import PathFollowAgent
from shepherd.env.goal.mazes import MAZES, MazeGeometry
from shepherd.env.goal.pointmaze import make_goal_env, make_goal_vector_env, observation, switch_map
from shepherd.harness.envs import goal_task
from shepherd.harness.schema import GoalEnvConfig

UMAZE = MAZES["UMaze"]
OPENED = [row[:] for row in UMAZE]  # the U's inner wall (2, 1) opened
OPENED[2][1] = 0
CLOSED = [row[:] for row in UMAZE]  # the top-left cell (1, 1) closed
CLOSED[1][1] = 1
SPLIT = [row[:] for row in UMAZE]  # (3, 2) closed: (3, 1) cut off from the rest
SPLIT[3][2] = 1
TOP_GOALS = [row[:] for row in UMAZE]  # goals only in the top row; starts in the other 0s
TOP_GOALS[1] = [1, "g", "g", "g", 1]
UP, NONE = 3, 4  # GoalVectorEnv's actions: 3 pushes +y, 4 not at all


@pytest.fixture(params=["pointmass", "pointmaze"])
def name(request):
    if request.param == "pointmaze":
        pytest.importorskip("gymnasium_robotics")
    return request.param


def config(name, **changes) -> dict:
    return asdict(GoalEnvConfig(name=name, **changes))


def place(env, xy, goal=None):
    """Put the ball at rest at (2,) xy (and the goal at goal), in either env."""
    base, xy = env.unwrapped, np.array(xy, float)
    if goal is not None:
        base.goal = np.array(goal, float)
    if hasattr(base, "point_env"):
        base.point_env.set_state(xy, np.zeros(2))
        base.update_target_site_pos()
    else:
        base.position, base.velocity = xy, np.zeros(2)


def ball(env) -> np.ndarray:
    base = env.unwrapped
    return base.point_env.data.qpos[:2].copy() if hasattr(base, "point_env") else base.position


def push(env, action, steps) -> np.ndarray:
    """Drive one env with a fixed GoalVectorEnv action; the ball's final (2,) position."""
    force = np.array([[0, -1], [-1, 0], [1, 0], [0, 1], [0, 0]], float)[action]
    for _ in range(steps):
        env.step(force)
    return ball(env)


def single(name, seed=0):
    env = make_goal_env(goal_task(config(name)))
    env.reset(seed=seed)
    return env


@pytest.mark.parametrize("maze_map, past_wall", [(UMAZE, False), (OPENED, True)])
def test_an_opened_wall_lets_the_ball_through(name, maze_map, past_wall):
    """From (3, 1) pushed +y for 1 s: UMaze's wall stops the ball's top at y = -0.5
    (its centre at -0.6); opened, it runs on up into row 1 (y > 0.5)."""
    env = single(name)
    place(env, (-1.0, -1.0), goal=(1.0, -1.0))
    assert switch_map(env, maze_map) is False
    y = push(env, UP, 100)[1]
    assert (y > 0.5) if past_wall else (-0.62 < y < -0.55)


def test_pointmass_and_mujoco_agree_on_the_walls_after_a_switch():
    pytest.importorskip("gymnasium_robotics")
    for maze_map in (UMAZE, OPENED, CLOSED):
        cells = []
        for name in ("pointmass", "pointmaze"):
            env = single(name)
            place(env, (1.0, -1.0), goal=(1.0, 1.0))  # (3, 3), up the U's right arm
            switch_map(env, maze_map)
            place(env, (-1.0, -1.0))  # (3, 1): up is the (2, 1) wall unless opened
            cells.append(MazeGeometry(maze_map).cell_of(push(env, UP, 100)).tolist())
        assert cells[0] == cells[1] == ([1, 1] if maze_map is OPENED else [3, 1])


def test_a_ball_in_a_closed_cell_restarts_as_reset_would(name):
    """The ball in (1, 1) when it closes: a new episode, drawn by the env's own stream
    where it was (not reseeded) from the new map, exactly as reset() draws it."""
    env = make_goal_env(goal_task(config(name, episode_steps=50)))
    env.reset(seed=3)
    push(env, NONE, 10)
    place(env, (-1.0, 1.0))
    state = env.unwrapped.np_random.bit_generator.state
    assert switch_map(env, CLOSED) is True
    twin = make_goal_env(goal_task(config(name, maze_map=CLOSED, episode_steps=50)))
    twin.unwrapped.np_random = np.random.Generator(np.random.PCG64())
    twin.unwrapped.np_random.bit_generator.state = state
    expected, _ = twin.reset()
    got = observation(env)
    for key in expected:
        assert np.array_equal(got[key], expected[key]), key
    maze = MazeGeometry(CLOSED)
    assert not maze.walls[tuple(maze.cell_of(ball(env)))]
    assert env._elapsed_steps == 0  # the TimeLimit counts the new episode
    assert got["observation"][2:].tolist() == [0.0, 0.0]


@pytest.mark.parametrize(
    "xy, maze_map, restarts",
    [
        ((-0.55, -1.0), SPLIT, True),  # its centre in free (3, 1), 5 cm into the new wall
        ((-0.65, -1.0), SPLIT, False),  # 5 cm clear of it
        ((-1.0, -0.598), UMAZE, False),  # 2 mm into the old wall above, as MuJoCo dents it
    ],
)
def test_only_a_new_wall_the_ball_overlaps_restarts_it(name, xy, maze_map, restarts):
    env = single(name)
    place(env, xy, goal=(1.0, 1.0))
    assert switch_map(env, maze_map) is restarts
    assert np.array_equal(ball(env), xy) is not restarts


def test_a_ball_left_free_keeps_its_state_and_its_time_limit(name):
    env = make_goal_env(goal_task(config(name, episode_steps=50)))
    env.reset(seed=1)
    place(env, (1.0, -1.0), goal=(0.0, 1.0))
    push(env, UP, 5)  # moving, 5 steps into the episode
    before = observation(env)
    assert switch_map(env, CLOSED) is False  # (3, 3) stays free
    after = observation(env)
    for key in before:
        assert np.array_equal(after[key], before[key]), key
    assert env._elapsed_steps == 5


@pytest.mark.parametrize("goal, moves", [((-1.0, -1.0), True), ((0.1, 1.2), False)])
def test_a_goal_outside_the_new_goal_cells_moves_into_them(name, goal, moves):
    """TOP_GOALS draws goals in row 1 only: a goal in (3, 1) is re-drawn there (a cell
    centre +-0.25 m); one in (1, 2) stays exactly where it is."""
    env = single(name)
    place(env, (1.0, -1.0), goal=goal)
    assert switch_map(env, TOP_GOALS) is False
    new = observation(env)["desired_goal"]
    assert np.array_equal(new, env.unwrapped.goal)
    if moves:
        centre = MazeGeometry(TOP_GOALS).cell_centre(MazeGeometry(TOP_GOALS).cell_of(new))
        assert MazeGeometry(TOP_GOALS).cell_of(new)[0] == 1
        assert np.abs(new - centre).max() <= 0.25
    else:
        assert new.tolist() == list(goal)
    if name == "pointmaze":  # the target site follows the goal
        site = env.unwrapped.model.site_pos[env.unwrapped.target_site_id][:2]
        assert np.array_equal(site, new)


def test_pointmass_and_mujoco_redraw_the_same_goal():
    pytest.importorskip("gymnasium_robotics")
    goals = []
    for name in ("pointmass", "pointmaze"):
        env = single(name, seed=11)
        place(env, (1.0, -1.0), goal=(-1.0, -1.0))
        switch_map(env, TOP_GOALS)
        goals.append(env.unwrapped.goal.copy())
    assert np.array_equal(goals[0], goals[1])


def run(name, switch_at=None, maze_map=CLOSED, steps=400) -> str:
    """The sha256 of a lifelong trajectory of two runs under fixed random actions, with
    the map switched before step switch_at."""
    env = make_goal_vector_env(goal_task(config(name, protocol="lifelong", reset_target=True)), 2)
    env.reset(seed=[5, 6])
    actions, digest = np.random.default_rng(0).integers(0, 5, (steps, 2)), hashlib.sha256()
    for t in range(steps):
        if t == switch_at:
            env.switch_map(maze_map)
        obs, reward, _, _, info = env.step(actions[t])
        for array in (obs["observation"], obs["desired_goal"], reward, info["green"]):
            digest.update(array.tobytes())
    return digest.hexdigest()


def test_the_same_switch_gives_the_same_trajectory_twice(name):
    switched = run(name, switch_at=200, maze_map=TOP_GOALS)
    assert run(name, switch_at=200, maze_map=TOP_GOALS) == switched
    assert run(name) != switched  # and the switch changed something (both goals moved to row 1)


def test_switching_to_the_same_map_changes_nothing(name):
    """Everything the ball's motion depends on is carried over: MuJoCo's rebuilt model
    continues bit for bit."""
    assert run(name, switch_at=200, maze_map=UMAZE) == run(name)


def test_a_map_of_another_size_is_refused(name):
    with pytest.raises(ValueError, match=r"\(5, 5\) rows x columns"):
        switch_map(single(name), MAZES["Open"])


def test_goal_vector_env_switch_returns_restarts_and_updates_the_arena(name):
    env = make_goal_vector_env(goal_task(config(name)), 2)
    env.reset(seed=[0, 1])
    place(env.envs[0], (-1.0, 1.0))  # in (1, 1), which CLOSED walls in
    place(env.envs[1], (1.0, -1.0), goal=(1.0, 1.0))
    arena = env.arena
    assert env.switch_map(CLOSED).tolist() == [True, False]
    assert env.arena.maze.walls[1, 1] and not arena.maze.walls[1, 1]
    assert (env.arena.size, env.arena.speed) == (arena.size, arena.speed)
    obs = env.observe()
    assert obs["observation"][1].tolist() == [1.0, -1.0, 0.0, 0.0]
    assert obs["desired_goal"][1].tolist() == [1.0, 1.0]
    assert np.array_equal(obs["observation"][0][:2], ball(env.envs[0]))
    assert np.array_equal(obs["desired_goal"][0], env.envs[0].unwrapped.goal)


def test_the_scripted_controller_built_after_a_switch_takes_the_opened_way(name):
    """From (3, 1) to a goal in (1, 1): round the U (+x first) in UMaze, straight up
    through the opened (2, 1) in OPENED."""
    env = make_goal_vector_env(goal_task(config(name)), 1)
    env.reset(seed=[0])
    place(env.envs[0], (-1.0, -1.0), goal=(-1.0, 1.0))
    first = []
    for maze_map in (UMAZE, OPENED):
        env.switch_map(maze_map)
        first.append(int(PathFollowAgent(env.arena).act(env.view(env.observe()))[0]))
    assert first == [2, UP]


def test_mujocos_maze_leaves_no_model_file_behind():
    # gymnasium-robotics writes each maze env's XML into the temp folder and keeps it: a
    # maze sweep left thousands there
    pytest.importorskip("gymnasium_robotics")
    env = make_goal_env(goal_task(config("pointmaze")))
    first = env.unwrapped.tmp_xml_file_path
    assert not os.path.exists(first)
    env.reset(seed=0)
    switch_map(env, OPENED)  # a switch builds the maze anew
    assert env.unwrapped.tmp_xml_file_path != first
    assert not os.path.exists(env.unwrapped.tmp_xml_file_path)
    env.step(np.zeros(2))  # the env plays on without its file
