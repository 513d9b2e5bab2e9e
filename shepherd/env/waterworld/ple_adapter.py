"""The real PyGame Learning Environment behind `WaterWorld`'s interface, for users who have `ple`.

`PLEWaterWorld` takes the same arguments, observations, actions, rewards and info as
`shepherd.env.WaterWorld`, and drives `ple.PLE(ple.games.waterworld.WaterWorld(...))`:
actions are mapped to PLE's key codes through `getActionSet()`, the player is read from
`getGameState()`, and resets go through `reset_game()` (or a new PLE with `rng=seed`).
Creeps are read from the game's sprite group, which keeps PLE's group order
(`getGameState()` splits them by colour and loses it).
"""

from __future__ import annotations

import os

import gymnasium
import numpy as np

from shepherd.env.actions import NUM_ACTIONS, action_space, check_actions
from shepherd.env.view import StepEvents, WorldView
from shepherd.env.waterworld.rules import Rules
from shepherd.env.waterworld.spaces import observation_space, waterworld_view

INSTALL_HINT = (
    "the PyGame Learning Environment (package 'ple') is not installed. It is not on PyPI: "
    "clone its source (ntasfi/PyGame-Learning-Environment on GitHub) and run "
    "'python -m pip install -e .' in it. Or use shepherd.env.WaterWorld, which plays PLE's "
    "WaterWorld rules exactly and needs no 'ple'"
)


def import_ple():
    """Return (ple.PLE, ple.games.waterworld.WaterWorld), or raise ImportError saying how to
    install PLE."""
    try:
        from ple import PLE
        from ple.games.waterworld import WaterWorld as PLEGame
    except ImportError as err:
        raise ImportError(INSTALL_HINT) from err
    return PLE, PLEGame


def installed_collision() -> str:
    """The installed pygame's float -> int Rect rule, which PLE's collisions follow: "round"
    (half away from zero, pygame >= 2.3) or "trunc" (older pygame, PLE's own era)."""
    import pygame

    return "round" if tuple(pygame.version.vernum)[:2] >= (2, 3) else "trunc"


def check_collision(collision: str) -> None:
    """Raise ValueError, naming both rules and the value to use, if `collision` is not the
    installed pygame's Rect rule: the real PLE would play that rule whatever is asked."""
    import pygame

    rule = installed_collision()
    if collision != rule:
        raise ValueError(
            f"collision={collision!r} cannot be played by the real PLE here: the installed "
            f"pygame {pygame.version.ver} converts Rect coordinates by {rule!r}, and PLE's "
            f"collisions follow it; use collision={rule!r} (or the game without PLE, "
            f"env=waterworld / shepherd.env.WaterWorld, which plays both)"
        )


class PLEWaterWorld(gymnasium.Env):
    """`shepherd.env.WaterWorld`'s interface over the `ple` package.

    Arguments are those of `WaterWorld`; `collision` must be the installed pygame's Rect
    rule (`installed_collision()`): it decides PLE's collisions whatever is asked, so another
    value is refused rather than recorded beside results it did not make.
    `render_mode="rgb_array"` returns the frame PLE's game drew as (H, W, 3): black before
    the first step, and, as in PLE, the frame of the last step played (a deal is not drawn
    until the next step).

    PLE's games draw on `game.screen`, which PLE sets to pygame's one display surface
    (`display.set_mode`), and `getScreenRGB` reads that display: two games in one process
    would draw on, and read, the same surface at the size of the last one made. Each game
    here gets its own surface of its size instead, and `render` reads that.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 30}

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
    ):
        self.rules = Rules(width, height, num_creeps, fps, collision, tick_reward, win_reward)
        check_collision(collision)
        os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
        self._PLE, self._Game = import_ple()
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be 'rgb_array' or None, got {render_mode!r}")
        self.render_mode = render_mode
        self.continuous = bool(continuous)
        self.observation_space = observation_space(self.rules)
        self.action_space = action_space()
        self._ple = None

    def _make(self, seed: int) -> None:
        r = self.rules
        game = self._Game(width=r.width, height=r.height, num_creeps=r.num_creeps)
        self._ple = self._PLE(
            game,
            fps=r.fps,
            force_fps=True,
            display_screen=False,
            rng=seed,
            reward_values={"tick": r.tick_reward, "win": r.win_reward},
        )
        game.screen = _own_screen(r.width, r.height)  # PLE set the shared display
        self._game = game
        self._keys = list(self._ple.getActionSet())  # [K_w, K_a, K_d, K_s, None]
        if len(self._keys) != NUM_ACTIONS:
            raise RuntimeError(f"PLE's WaterWorld has {len(self._keys)} actions, expected 5")

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        if seed is not None or self._ple is None:
            seed = int(np.random.SeedSequence().generate_state(1)[0]) if seed is None else seed
            self._make(seed)  # PLE deals its first board at construction
        else:
            self._ple.reset_game()
        obs = self._observe()
        return obs, self._info(obs, 0, 0, False, False)

    def step(self, action):
        if self._ple is None:
            raise RuntimeError("call reset() before step()")
        action = int(check_actions(np.asarray(action).reshape(())))
        before = set(self._game.creeps.sprites())
        reward = float(self._ple.act(self._keys[action]))
        caught = before - set(self._game.creeps.sprites())
        green = sum(c.TYPE == "GOOD" for c in caught)
        over = bool(self._ple.game_over())
        redealt = False
        if over and self.continuous:
            self._ple.reset_game()
            while self._ple.game_over():  # an all-red deal: deal again
                self._ple.reset_game()
            redealt = True
        obs = self._observe()
        terminated = over and not self.continuous
        return (
            obs,
            reward,
            terminated,
            False,
            self._info(obs, green, len(caught) - green, over, redealt),
        )

    def _observe(self) -> np.ndarray:
        state = self._ple.getGameState()
        values = [
            state["player_x"],
            state["player_y"],
            state["player_velocity_x"],
            state["player_velocity_y"],
        ]
        for creep in self._game.creeps.sprites():
            values += (1.0 if creep.TYPE == "GOOD" else 0.0, creep.pos.x, creep.pos.y)
        return np.array(values, np.float64)

    def _info(self, obs, green, red, game_over, redealt) -> dict:
        return {
            "player": obs[:4],
            "creeps": obs[4:].reshape(-1, 3),
            "green": green,
            "red": red,
            "game_over": bool(game_over or self._ple.game_over()),
            "redealt": redealt,
            "score": float(self._game.getScore()),
        }

    def render(self):
        """(H, W, 3) uint8: this game's own screen (None without render_mode="rgb_array")."""
        if self.render_mode != "rgb_array" or self._ple is None:
            return None
        import pygame

        # what PLE's getScreenRGB does, on this game's surface rather than the display
        return np.transpose(pygame.surfarray.array3d(self._game.screen), (1, 0, 2)).copy()


def _own_screen(width: int, height: int):
    """A black (W, H) surface of the display's format (PLE's set_mode(dims, 0, 32))."""
    import pygame

    return pygame.Surface((width, height), 0, 32)


class PLEVectorEnv:
    """E real PLE games behind `WaterWorldVectorEnv`'s step and reset, stepped one by one
    (PLE has no batched mode); used by the harness for `env=ple`."""

    def __init__(self, num_envs: int, continuous: bool = True, **kwargs):
        self.num_envs = num_envs
        self.continuous = continuous
        self.envs = [PLEWaterWorld(continuous=continuous, **kwargs) for _ in range(num_envs)]

    def reset(self, *, seed=None, options=None):
        seeds = [None] * self.num_envs if seed is None else list(seed)
        results = [env.reset(seed=s) for env, s in zip(self.envs, seeds)]
        return np.stack([obs for obs, _ in results]), _stack_info([i for _, i in results])

    @staticmethod
    def view(obs: np.ndarray) -> WorldView:
        """(E, obs) observations -> the `WorldView` agents read (PLE's two axes)."""
        return waterworld_view(obs)

    @staticmethod
    def events(info: dict) -> StepEvents:
        """A step's info -> its catches and re-deals (`StepEvents`)."""
        return StepEvents.from_info(info)

    def step(self, actions):
        results = [env.step(int(a)) for env, a in zip(self.envs, actions)]
        obs, reward, terminated, truncated, infos = zip(*results)
        return (
            np.stack(obs),
            np.array(reward),
            np.array(terminated),
            np.array(truncated),
            _stack_info(infos),
        )


def _stack_info(infos) -> dict:
    return {key: np.stack([np.asarray(info[key]) for info in infos]) for key in infos[0]}
