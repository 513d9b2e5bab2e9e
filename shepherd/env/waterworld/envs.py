"""WaterWorld as Gymnasium envs: `WaterWorld` (one board) and `WaterWorldVectorEnv` (E boards)."""

from __future__ import annotations

import dataclasses

import gymnasium
import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from shepherd.checks import positive_int
from shepherd.env.actions import action_space, check_actions
from shepherd.env.view import StepEvents, WorldView
from shepherd.env.waterworld.board import Boards
from shepherd.env.waterworld.render import RENDER_MODES, Renderer, check_render_scale
from shepherd.env.waterworld.rules import Rules
from shepherd.env.waterworld.single_nd import make_board
from shepherd.env.waterworld.spaces import observation_size, observation_space, waterworld_view


def _fresh_seed() -> int:
    """A seed from OS entropy, for a first reset without one (Gymnasium's convention)."""
    return int(np.random.SeedSequence().generate_state(1)[0])


class WaterWorld(gymnasium.Env):
    """PyGame Learning Environment's WaterWorld, rule for rule and bit for bit.

    The player (a blue dot) moves with inertia on a W x H board among C creeps; catching a
    green creep pays +1, a red one -1, and each caught creep is replaced at once by a new
    one of random colour. The step that leaves no green creep pays `win_reward` (+5) and
    ends the game, unless `continuous` deals a new board at once. The rules are those of
    PLE's `waterworld.py` (docs/waterworld.md): `reset(seed=s)` deals the board that
    `PLE(WaterWorld(...), rng=s)` deals at construction, and the same actions then give the
    same states, to the last bit.

    ## Action space
    `Discrete(5)`, PLE's action set in order: 0 up, 1 left, 2 right, 3 down, 4 noop. An
    action is a one-step velocity impulse of 0.25 W px/s (not a held key).

    ## Observation space
    A float64 `Box` of shape (4 + 3C,), raw pixels and px/s as PLE reports them:

    | index          | value                                   | range                    |
    |----------------|-----------------------------------------|--------------------------|
    | 0, 1           | player x, y (its collision-rect centre) | [0, W - 2r], [0, H - 2r] |
    | 2, 3           | player vx, vy after friction            | (-9.75 W, 9.75 W)        |
    | 4 + 3k         | creep k is green (1.0) or red (0.0)     | {0, 1}                   |
    | 5 + 3k, 6 + 3k | creep k centre x, y                     | [r, W - r], [r, H - r]   |

    r = round(0.047 W). Creeps are in PLE's sprite-group order: a caught creep's
    replacement goes to the end. A creep just dealt may sit up to H - 1.5r on either axis
    until it first moves (PLE draws x from the height range too).

    ## Rewards
    The score difference per step, as PLE's `act` returns it: +1 per green and -1 per red
    creep caught, `win_reward` on the step that removes the last green, `tick_reward` on
    every step. PLE's `positive`/`negative` reward values do not reach WaterWorld, so they
    are not options here.

    ## Episode end
    `terminated` is True once no green creep is left (PLE's `game_over()`); a reset can
    deal an all-red board, which is over at once (`info["game_over"]`). Stepping a finished
    board changes nothing and pays 0, as in PLE. There is no truncation; wrap the env in
    `TimeLimit` for one. With `continuous=True` a finished board is re-dealt within the
    same step (`info["redealt"]`), dealing again while the deal is all red, and the episode
    never terminates: a 150,000-step life is one loop. A reset that deals an all-red board
    (a dead first deal) leaves it to the first step, which ignores its action, pays 0 and
    re-deals (`game_over` and `redealt` both True), as PLE does through the adapter.

    ## Info
    After every reset and step: `player` (4,) [x, y, vx, vy]; `creeps` (C, 3) [is_good, x,
    y]; `green`, `red` (catches this step); `game_over`; `redealt`; `score` (since the
    deal). `player` and `creeps` are views of the observation.

    ## Arguments
    width, height, num_creeps, fps: as PLE's (`num_creeps` defaults to PLE's 3; the paper
    uses 8). collision: "round" (pygame >= 2.3, default) or "trunc" (older pygame), the
    float -> int rule of pygame's Rect, which decides collisions. tick_reward, win_reward:
    PLE's `tick` and `win` reward values. continuous: see above. render_mode: None,
    "rgb_array" (frames (H, W, 3) uint8) or "human" (a pygame window); render_scale: zoom, a
    positive integer (None: 1 for frames, about 480 px for a window).

    ## Other numbers of axes
    `dims=1` or `dims=3` plays the same rules per axis on a line of `width` px or a box of
    width x height x `depth` px (docs/dimensions.md). Actions become 2D + 1: D = 1 is
    [left, right, noop], D = 3 is PLE's four then [in (-z), out (+z), noop]; noop is
    always the last. The observation is [pos (D), vel (D), (is_good, centre (D)) x C], info's
    `player` (2D,) and `creeps` (C, 1 + D). Only D = 2 renders.

    ## Version history
    v0: first release, matching PLE HEAD 3dbe79d.
    v0 (dims): `dims` and `depth` added; the default D = 2 is unchanged to the bit.
    """

    metadata = {"render_modes": list(RENDER_MODES), "render_fps": 30}

    def __init__(
        self,
        width: int = 48,
        height: int = 48,
        num_creeps: int = 3,
        fps: int = 30,
        collision: str = "round",
        tick_reward: float = 0.0,
        win_reward: float = 5.0,
        continuous: bool = False,
        render_mode: str | None = None,
        render_scale: int | None = None,
        dims: int = 2,
        depth: int = 48,
    ):
        self.rules = Rules(
            width, height, num_creeps, fps, collision, tick_reward, win_reward, dims, depth
        )
        render_scale = check_render_scale(render_scale)  # refused even without a render_mode
        self.render_mode = render_mode
        self.metadata = {**self.metadata, "render_fps": fps}
        self.board = make_board(self.rules, continuous=bool(continuous))
        self._dims, self._num_actions = self.rules.dims, self.rules.num_actions
        self.observation_space = observation_space(self.rules)
        self.action_space = action_space(self.rules.num_actions)
        self._renderer = (
            None if render_mode is None else Renderer(self.rules, render_mode, render_scale, fps)
        )
        self._dealt = False

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        if seed is None and not self._dealt:
            seed = _fresh_seed()
        self.board.deal(seed)
        self._dealt = True
        obs = self._observe()
        if self.render_mode == "human":
            self.render()
        return obs, self._info(obs, 0, 0, False, False)

    def step(self, action):
        if not self._dealt:
            raise RuntimeError("call reset() before step()")
        if isinstance(action, (int, np.integer)) and 0 <= action < self._num_actions:
            action = int(action)
        else:
            action = int(check_actions(np.asarray(action).reshape(()), self.rules.dims))
        reward, green, red, game_over, redealt = self.board.step(action)
        obs = self._observe()
        if self.render_mode == "human":
            self.render()
        terminated = self.board.over and not self.board.continuous
        return obs, reward, terminated, False, self._info(obs, green, red, game_over, redealt)

    def view(self, obs: np.ndarray) -> WorldView:
        """An observation (obs,) -> the `WorldView` agents read (E = 1): the player, and
        the creeps as the goals, green ones good."""
        return waterworld_view(obs, self._dims)

    def _observe(self) -> np.ndarray:
        return np.array(self.board.observation(), np.float64)

    def _info(self, obs, green, red, game_over, redealt) -> dict:
        d = self._dims
        return {
            "player": obs[: 2 * d],
            "creeps": obs[2 * d :].reshape(-1, 1 + d),
            "green": green,
            "red": red,
            "game_over": bool(game_over or self.board.over),
            "redealt": bool(redealt),
            "score": self.board.score,
        }

    def render(self):
        if self._renderer is None:
            gymnasium.logger.warn(
                "render() called without a render_mode; pass "
                "render_mode='rgb_array' or 'human' to WaterWorld"
            )
            return None
        b = self.board
        good = np.array([c[0] for c in b.creeps], bool)
        creeps = np.array([c[1:3] for c in b.creeps], np.float64).reshape(-1, 2)
        return self._renderer.draw(np.array(b.pos), good, creeps)

    def close(self):
        if self._renderer is not None:
            self._renderer.close()


def with_masks(info: dict, num_envs: int) -> dict:
    """A vector env's info as Gymnasium's vector envs build it (`VectorEnv._add_info`):
    each key followed by its mask `_key`, (E,) bool, True where board b has the key; every
    board has every key on every step, so the masks are all True."""
    out = {}
    for key, value in info.items():
        out[key], out[f"_{key}"] = value, np.ones(num_envs, bool)
    return out


class WaterWorldVectorEnv(VectorEnv):
    """E WaterWorld boards stepped in lockstep by numpy; board b is bit-identical to a
    `WaterWorld` reset with the same seed and given the same actions.

    Takes `num_envs` and then the keyword arguments of `WaterWorld`. Observations are
    (E, 4 + 3C) in `WaterWorld`'s layout ((E, 2D + (1 + D)C) with `dims`); info holds the
    same keys with a leading E axis, each with its Gymnasium mask `_key` (`with_masks`).
    `reset(seed=s)` seeds board b with s + b (Gymnasium's convention; a list gives one seed
    per board); `options={"reset_mask": mask}` deals only the masked boards. Without
    `continuous`, a finished board is dealt again on the next step (Gymnasium's
    NEXT_STEP autoreset: that step ignores its action, pays 0 and returns the new deal).
    """

    metadata = {
        "render_modes": list(RENDER_MODES),
        "render_fps": 30,
        "autoreset_mode": AutoresetMode.NEXT_STEP,
    }

    def __init__(
        self,
        num_envs: int = 1,
        width: int = 48,
        height: int = 48,
        num_creeps: int = 3,
        fps: int = 30,
        collision: str = "round",
        tick_reward: float = 0.0,
        win_reward: float = 5.0,
        continuous: bool = False,
        render_mode: str | None = None,
        render_scale: int | None = None,
        dims: int = 2,
        depth: int = 48,
    ):
        self.rules = Rules(
            width, height, num_creeps, fps, collision, tick_reward, win_reward, dims, depth
        )
        positive_int("num_envs", num_envs)
        render_scale = check_render_scale(render_scale)  # refused even without a render_mode
        self.num_envs = int(num_envs)
        self.render_mode = render_mode
        self.boards = Boards(self.rules, self.num_envs, continuous=bool(continuous))
        self.single_observation_space = observation_space(self.rules)
        self.single_action_space = action_space(self.rules.num_actions)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._renderer = (
            None if render_mode is None else Renderer(self.rules, render_mode, render_scale, fps)
        )
        self._dealt = False
        self._pending = np.zeros(self.num_envs, bool)  # finished last step: deal on this one
        d = self.rules.dims
        self._obs_size = observation_size(self.rules.num_creeps, d)
        self._creep_columns = [slice(2 * d + k, None, 1 + d) for k in range(1 + d)]

    @property
    def continuous(self) -> bool:
        return self.boards.continuous

    def reset(self, *, seed=None, options: dict | None = None):
        super().reset(seed=seed if isinstance(seed, (int, np.integer)) else None)
        e = self.num_envs
        mask = np.ones(e, bool)
        if options and "reset_mask" in options:
            mask = np.asarray(options["reset_mask"], bool)
            if mask.shape != (e,):
                raise ValueError(f"reset_mask must have shape ({e},), got {mask.shape}")
        boards = np.flatnonzero(mask)
        if seed is None and not self._dealt:
            seed = _fresh_seed()
        if seed is None:
            seeds = None
        elif isinstance(seed, (int, np.integer)):
            seeds = [int(seed) + int(b) for b in boards]
        else:
            if len(seed) != e:
                raise ValueError(f"seed must be an int or a list of {e} ints, got {seed!r}")
            seeds = [seed[b] for b in boards]
        self.boards.deal(boards, seeds)
        self._dealt = True
        self._pending[boards] = False
        obs = self._observe()
        zeros = np.zeros(e, np.int64)
        return obs, self._info(obs, zeros, zeros, np.zeros(e, bool), np.zeros(e, bool))

    def step(self, actions):
        if not self._dealt:
            raise RuntimeError("call reset() before step()")
        actions = check_actions(actions, self.rules.dims)
        if actions.shape != (self.num_envs,):
            raise ValueError(f"actions must have shape ({self.num_envs},), got {actions.shape}")
        result = self.boards.step(actions)
        pending = self._pending
        if pending.any():
            self.boards.deal(np.flatnonzero(pending))
        obs = self._observe()
        if self.boards.continuous:
            terminated = np.zeros(self.num_envs, bool)
        else:
            terminated = self.boards.over.copy()
            terminated[pending] = False  # a fresh deal starts an episode, even an all-red one
            self._pending = terminated.copy()
        info = self._info(obs, result.green, result.red, result.game_over, result.redealt)
        return obs, result.reward, terminated, np.zeros(self.num_envs, bool), info

    def change_creeps(self, num_creeps: int) -> None:
        """From now on every board has `num_creeps` creeps: each is dealt afresh at once
        (player to the centre, new creeps), its random stream continuing, as a re-deal
        after a cleared board does (a task event, shepherd/lifelong). The rules, spaces
        and observation size follow. Continuous play only."""
        if not self.boards.continuous:
            raise ValueError("change_creeps needs continuous play (a board dealt once)")
        self.rules = dataclasses.replace(
            self.rules, num_creeps=positive_int("num_creeps", num_creeps)
        )
        self.boards = self.boards.with_rules(self.rules)
        self.single_observation_space = observation_space(self.rules)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self._obs_size = observation_size(self.rules.num_creeps, self.rules.dims)

    def observe(self) -> np.ndarray:
        """(E, obs) the boards' observations now, without stepping."""
        return self._observe()

    def view(self, obs: np.ndarray) -> WorldView:
        """(E, obs) observations -> the `WorldView` agents read: the players, and the
        creeps as the goals, green ones good."""
        return waterworld_view(obs, self.rules.dims)

    @staticmethod
    def events(info: dict) -> StepEvents:
        """A step's info -> its catches and re-deals (`StepEvents`)."""
        return StepEvents.from_info(info)

    def _observe(self) -> np.ndarray:
        b, d = self.boards, self.rules.dims
        obs = np.empty((self.num_envs, self._obs_size))
        obs[:, 0:d] = b.pos
        obs[:, d : 2 * d] = b.vel
        for column, values in zip(self._creep_columns, b.creeps_in_group_order()):
            obs[:, column] = values  # is_good, then the creeps' axes
        return obs

    def _info(self, obs, green, red, game_over, redealt) -> dict:
        """`WaterWorld`'s info keys with a leading E axis; `game_over` (E,) is, as there, the
        step's game over (kept when continuous play re-dealt) or a board over now."""
        d = self.rules.dims
        return with_masks(
            {
                "player": obs[:, : 2 * d],
                "creeps": obs[:, 2 * d :].reshape(self.num_envs, -1, 1 + d),
                "green": green,
                "red": red,
                "game_over": game_over | self.boards.over,
                "redealt": redealt,
                "score": self.boards.score.copy(),
            },
            self.num_envs,
        )

    def render(self):
        if self._renderer is None:
            gymnasium.logger.warn("render() called without a render_mode")
            return None
        obs = self._observe()
        frames = []
        for b in range(self.num_envs if self.render_mode == "rgb_array" else 1):
            creeps = obs[b, 4:].reshape(-1, 3)
            frames.append(self._renderer.draw(obs[b, :2], creeps[:, 0] > 0.5, creeps[:, 1:]))
        return tuple(frames) if self.render_mode == "rgb_array" else None

    def close_extras(self, **kwargs):
        if self._renderer is not None:
            self._renderer.close()
