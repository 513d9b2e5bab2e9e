"""The world view agents read (`shepherd.env.view`): WaterWorld's, a one-goal toy's, and the
placement cache that must not serve a refilled observation buffer's old cells."""

import numpy as np
import pytest

from shepherd.agents.multi import MultiShepherd
from shepherd.agents.shepherd import Shepherd
from shepherd.env import Rules, WaterWorld, WaterWorldVectorEnv
from shepherd.env.view import StepEvents, WorldView

KERNELS = ["numpy", "numba"]


def test_waterworld_gives_the_view_of_its_observations():
    env = WaterWorldVectorEnv(3, num_creeps=4, continuous=True)
    obs, _ = env.reset(seed=0)
    obs, *_, info = env.step(np.array([0, 2, 4]))
    view = env.view(obs)
    assert (view.num_runs, view.dims, view.num_goals) == (3, 2, 4)
    np.testing.assert_array_equal(view.point, obs[:, :2])
    np.testing.assert_array_equal(view.velocity, obs[:, 2:4])
    creeps = obs[:, 4:].reshape(3, 4, 3)
    np.testing.assert_array_equal(view.goals, creeps[:, :, 1:])
    np.testing.assert_array_equal(view.good, creeps[:, :, 0] > 0.5)
    events = env.events(info)
    np.testing.assert_array_equal(events.good, info["green"])
    np.testing.assert_array_equal(events.bad, info["red"])
    np.testing.assert_array_equal(events.reset, info["redealt"])
    single = WaterWorld(num_creeps=4, dims=3)
    one, _ = single.reset(seed=1)
    view = single.view(one)
    assert view.goals.shape == (1, 4, 3) and view.point.tolist() == [one[:3].tolist()]


class PointToGoal:
    """A toy world that is not WaterWorld: E points in a box, each with ONE goal (good),
    thrust per action as WaterWorld's; a point reaching its goal gets a new one. It hands
    out `WorldView`s only."""

    def __init__(self, rules: Rules, num_runs: int, seed: int = 0):
        self.rules, self.rng = rules, np.random.default_rng(seed)
        self.point = np.full((num_runs, 2), 20.0)
        self.velocity = np.zeros((num_runs, 2))
        self.goal = self.rng.uniform(0, rules.player_max, (num_runs, 1, 2))

    def view(self) -> WorldView:
        good = np.ones((len(self.point), 1), bool)
        return WorldView(self.point.copy(), self.velocity.copy(), self.goal.copy(), good)

    def step(self, actions) -> StepEvents:
        self.velocity = 0.9 * self.velocity + self.rules.thrust[actions] * self.rules.speed
        self.point = np.clip(self.point + self.velocity * self.rules.dt, 0, self.rules.player_max)
        reached = np.abs(self.point - self.goal[:, 0]).max(axis=1) < 4.0
        self.goal[reached, 0] = self.rng.uniform(0, self.rules.player_max, (reached.sum(), 2))
        return StepEvents(reached.astype(int), np.zeros(len(reached), int), np.zeros_like(reached))


def waterworld_layout(view: WorldView) -> np.ndarray:
    """The same world as WaterWorld's observation columns."""
    creeps = np.concatenate([view.good[:, :, None].astype(float), view.goals], axis=2)
    return np.concatenate([view.point, view.velocity, creeps.reshape(view.num_runs, -1)], axis=1)


@pytest.mark.parametrize("kernels", KERNELS)
def test_a_shepherd_acts_and_learns_on_a_one_goal_toy_world(kernels):
    rules = Rules(num_creeps=1)
    toy = PointToGoal(rules, 3)
    agent = Shepherd(5, rules, 3, rng=0, velocity_bins=3, kernels=kernels)
    # the same agent fed the toy's world in WaterWorld's columns: it reads only the view
    same = Shepherd(5, rules, 3, rng=0, velocity_bins=3, kernels=kernels)
    reached = 0
    view = toy.view()
    for _ in range(400):
        actions = agent.act(view)
        np.testing.assert_array_equal(actions, same.act(waterworld_layout(view)))
        events = toy.step(actions)
        next_view = toy.view()
        agent.learn(view, actions, events.good, next_view, ~events.reset)
        same.learn(waterworld_layout(view), actions, 0, waterworld_layout(next_view))
        reached += events.good.sum()
        view = next_view
    assert agent.q.any() and reached > 0
    np.testing.assert_array_equal(agent.q, same.q)
    assert agent.field(view).shape == (3, rules.num_actions)


class OneBuffer:
    """A WaterWorldVectorEnv that refills ONE observation array in place each step, as
    some envs and wrappers do to avoid an allocation."""

    def __init__(self, env):
        self.env, self.buffer = env, None

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        self.buffer = obs.copy()
        return self.buffer, info

    def step(self, actions):
        obs, reward, terminated, truncated, info = self.env.step(actions)
        self.buffer[:] = obs
        return self.buffer, reward, terminated, truncated, info


def play(agent, env, steps: int) -> None:
    obs, _ = env.reset(seed=[0, 1])
    for _ in range(steps):
        actions = agent.act(obs)
        before = obs.copy()  # s: the loop keeps it, as the env may overwrite obs
        obs, reward, _, _, info = env.step(actions)
        agent.learn(before, actions, reward, obs, ~info["redealt"])


@pytest.mark.parametrize("kernels", KERNELS)
@pytest.mark.parametrize("multi", [False, True])
def test_an_env_that_refills_its_observation_buffer_teaches_what_fresh_arrays_do(kernels, multi):
    """The placement cache matched observations by identity: the refilled buffer (s' of
    this step) was the array it had placed when acting (s), so every Id learned (s, a, s)."""

    def make():
        if multi:
            return MultiShepherd.of([3, 7], Rules(num_creeps=4), 2, rng=0, kernels=kernels)
        return Shepherd(5, Rules(num_creeps=4), 2, rng=0, kernels=kernels)

    fresh, reused = make(), make()
    play(fresh, WaterWorldVectorEnv(2, num_creeps=4, continuous=True), 300)
    play(reused, OneBuffer(WaterWorldVectorEnv(2, num_creeps=4, continuous=True)), 300)
    shepherds = (fresh.shepherds, reused.shepherds) if multi else ([fresh], [reused])
    for a, b in zip(*shepherds):
        assert a.q.any()
        np.testing.assert_array_equal(a.q, b.q)


def test_the_placement_cache_serves_each_observation_its_own_cells_in_any_order():
    """Hits move to the front and a miss refills the least recently used buffer, so the
    two Placements of one call (s, s') stay intact whatever was asked before."""
    from shepherd.agents.grid import Grid
    from shepherd.agents.placement import Placement, PlacementCache
    from shepherd.env.waterworld.spaces import waterworld_view

    rules = Rules(num_creeps=3)
    grid = Grid(7, np.zeros(2), rules.player_max)
    env = WaterWorldVectorEnv(2, num_creeps=3, continuous=True)
    frames = [env.reset(seed=0)[0]]
    for t in range(4):
        frames.append(env.step(np.array([t % 5, 2]))[0])
    cache = PlacementCache()
    for i in [0, 1, 0, 2, 1, 1, 3, 0, 4, 3, 2]:
        buffer = frames[i].copy()  # a new array each time: found by its contents
        want = Placement(waterworld_view(frames[i])).cells(grid)
        placement = cache(buffer)
        buffer[:] = -1.0  # the game reuses its buffer: the Placement holds a copy
        np.testing.assert_array_equal(placement.cells(grid), want)
        np.testing.assert_array_equal(placement.good, frames[i][:, 4::3] > 0.5)
