"""Baselines behind the same interface: random, greedy-velocity, and a monolithic tabular Q."""

from __future__ import annotations

import numpy as np

from shepherd.agents.base import Agent, RunDraws, choose, draws_per_step, run_generators
from shepherd.agents.grid import Grid
from shepherd.agents.placement import as_view
from shepherd.checks import finite_number, positive_int, probability
from shepherd.env.actions import NUM_ACTIONS
from shepherd.env.waterworld.policies import greedy_velocity
from shepherd.env.waterworld.rules import Rules


class RandomAgent(Agent):
    """Uniform actions: the floor any learner must clear. `num_actions`: the game's A
    (`Rules.num_actions`; PLE's 5 by default)."""

    def __init__(self, num_runs: int = 1, rng=None, num_actions: int = NUM_ACTIONS):
        self.num_runs = positive_int("num_runs", num_runs)
        self.num_actions = positive_int("num_actions", num_actions)
        self.draws = RunDraws(run_generators(rng, self.num_runs), 1)

    def act(self, obs: np.ndarray) -> np.ndarray:
        return (self.draws.next()[:, 0] * self.num_actions).astype(np.intp)


class GreedyVelocityAgent(Agent):
    """The hand-coded controller PLE's greedy-velocity figures were measured with
    (docs/waterworld.md): steer the velocity toward gain x
    the offset to the nearest green creep. It reads the game state and ignores red creeps;
    on the real PLE it collects about 4,800 points per 50,000 steps with 8 creeps. It
    steers per axis, so it plays any `rules.dims`."""

    def __init__(self, rules: Rules, num_runs: int = 1, gain: float = 5.0, rng=None):
        self.num_runs = positive_int("num_runs", num_runs)
        self.speed = rules.speed
        self.dims, self.thrust = rules.dims, rules.thrust
        self.gain = finite_number("gain", gain)

    def act(self, obs) -> np.ndarray:
        view = as_view(obs, self.dims)
        return greedy_velocity(
            view.point, view.velocity, view.good, view.goals, self.speed, self.gain, self.thrust
        )


class MonolithicQ(Agent):
    """One tabular Q-learner on the game's own reward: the "equivalent monolithic agent".

    State = (the player's cell on an N x N grid over its reachable box) x (the offset to the
    nearest green creep on an M x M grid over [-W, W] x [-H, H]) x (the same for the
    nearest red creep): N^2 M^4 states. With no creep of a colour its offset is the centre
    bin. Q-learning with the `max` target, epsilon-greedy, uniform tie-break. On D axes
    the grids are D-dimensional: N^D M^(2D) states (for D = 3, N = 7, M = 5: 5.4 million).

    Args:
        rules: the game's constants.
        num_runs: E.
        resolution: N for the player's own cell (default 7).
        offset_resolution: M per axis for each creep offset (default 5).
        alpha, gamma, epsilon, q_init: as for the Shepherds.
        rng: the runs' generators (see `shepherd.agents.base.run_generators`).
    """

    def __init__(
        self,
        rules: Rules,
        num_runs: int = 1,
        resolution: int = 7,
        offset_resolution: int = 5,
        alpha: float = 0.2,
        gamma: float = 0.9,
        epsilon: float = 0.05,
        q_init: float = 0.0,
        rng=None,
        dtype="float32",
    ):
        resolution = positive_int("resolution", resolution)
        offset_resolution = positive_int("offset_resolution", offset_resolution)
        self.num_runs = positive_int("num_runs", num_runs)
        self.draws = RunDraws(run_generators(rng, self.num_runs), draws_per_step(rules.num_actions))
        self.dims = rules.dims
        self.alpha = probability("alpha", alpha)
        self.gamma = probability("gamma", gamma)
        self.epsilon = probability("epsilon", epsilon)
        self.own = Grid(resolution, np.zeros(rules.dims), rules.player_max)
        span = np.array(rules.size, float)
        self.offset = Grid(offset_resolution, -span, span)
        m2 = self.offset.num_cells
        self.num_states = self.own.num_cells * m2 * m2
        self.q = np.full(
            (num_runs, self.num_states, rules.num_actions),
            finite_number("q_init", q_init),
            np.dtype(dtype),
        )
        self._runs = np.arange(num_runs)

    def states(self, obs) -> np.ndarray:
        """(E, obs) -> (E,) state indices."""
        view = as_view(obs, self.dims)
        own = self.own.cells(view.point)
        offsets = view.goals - view.point[:, None]  # (E, C, D)
        dist = (offsets**2).sum(axis=2)
        good = view.good
        m2 = self.offset.num_cells
        parts = []
        for mask in (good, ~good):
            nearest = np.where(mask, dist, np.inf).argmin(axis=1)
            off = offsets[self._runs, nearest]
            cell = self.offset.cells(off)
            parts.append(np.where(mask.any(axis=1), cell, m2 // 2))
        return (own * m2 + parts[0]) * m2 + parts[1]

    def act(self, obs: np.ndarray) -> np.ndarray:
        return choose(self.q[self._runs, self.states(obs)], self.epsilon, self.draws.next())

    def learn(self, obs, actions, rewards, next_obs, valid=None) -> None:
        runs = self._runs if valid is None else np.flatnonzero(valid)
        s, s_next = self.states(obs)[runs], self.states(next_obs)[runs]
        a = np.asarray(actions)[runs]
        y = np.asarray(rewards, self.q.dtype)[runs] + self.gamma * self.q[runs, s_next].max(axis=1)
        q_sa = self.q[runs, s, a]
        self.q[runs, s, a] = q_sa + self.alpha * (y - q_sa)


#: The velocity one step of full force adds to PointMaze's ball (m/s): dt 0.01 s x 100 N
#: / 4.19 kg; the scripted controller's model of what an action does.
MAZE_IMPULSE = 0.01 * 100.0 / 4.19


class PathFollowAgent(Agent):
    """A hand-written maze controller with the map: a reference, not a learner.

    It knows the walls (the learners do not): each step it finds the next cell on a
    shortest 4-connected path from the point's cell to the goal's (breadth-first over
    the map, tabulated once for every pair of free cells), and steers as greedy-velocity
    does toward that cell's centre, or toward the goal itself once in the goal's cell:
    the action whose next velocity is closest to gain x the offset. Vectorised over runs.

    Args:
        arena: a maze task's `shepherd.env.goal.vector.PointArena` (its `maze` set).
        num_runs: E.
        gain: desired velocity (m/s) per metre of offset.
    """

    def __init__(self, arena, num_runs: int = 1, gain: float = 5.0):
        if getattr(arena, "maze", None) is None:
            raise ValueError("the scripted controller needs a maze task (env=pointmaze)")
        self.num_runs = positive_int("num_runs", num_runs)
        self.gain = finite_number("gain", gain)
        self.maze, self.thrust = arena.maze, arena.thrust
        walls = self.maze.walls
        self._cols = walls.shape[1]
        cells = np.argwhere(~walls)  # (F, 2) free cells
        index = {tuple(c): i for i, c in enumerate(cells)}
        # next_cell[g, c]: the flat index of the next cell from c toward goal cell g
        flat = cells[:, 0] * self._cols + cells[:, 1]
        self._next = np.zeros((walls.size, walls.size), np.intp)
        for g, goal in enumerate(cells):
            dist = self.maze.distances_to(goal)
            for c, cell in enumerate(cells):
                best = flat[c]
                for di, dj in ((-1, 0), (1, 0), (0, -1), (0, 1)):
                    n = (cell[0] + di, cell[1] + dj)
                    if n in index and 0 <= dist[n] < dist[tuple(cell)]:
                        best = n[0] * self._cols + n[1]
                        break
                self._next[flat[g], flat[c]] = best
        self._centres = self.maze.cell_centre(
            np.stack(np.unravel_index(np.arange(walls.size), walls.shape), -1)
        )  # (R C, 2), in the env's coordinates

    def act(self, obs) -> np.ndarray:
        view = as_view(obs, 2)
        low = self.maze.low
        point, goal = view.point + low, view.goals[:, 0] + low  # back to the env's frame
        here, there = (self._flat(point), self._flat(goal))
        step = self._next[there, here]
        waypoint = np.where((here == there)[:, None], goal, self._centres[step])
        good = np.ones((len(point), 1), bool)
        return greedy_velocity(
            point, view.velocity, good, waypoint[:, None], MAZE_IMPULSE, self.gain, self.thrust
        )

    def _flat(self, xy: np.ndarray) -> np.ndarray:
        cell = self.maze.cell_of(xy)
        return cell[:, 0] * self._cols + cell[:, 1]
