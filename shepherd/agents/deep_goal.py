"""Deep baselines on goal tasks (env.name pointmaze or pointmass): stable-baselines3's SAC
on the env's continuous force, and DQN or PPO on the 5 discrete actions the tabular agents
use, each with sb3's `MultiInputPolicy` on the dict observation; with agent.her, SAC and
DQN learn through sb3's HerReplayBuffer (Hindsight Experience Replay).

As on WaterWorld (shepherd/agents/deep.py), each run trains alone on its own env and a
wrapper (`GoalRecorder`) records every env step into the Trace a tabular run gives, with
the same per-step meaning as `shepherd.env.goal.vector.GoalVectorEnv.step`: the env's reward;
green 1 on the step the point enters the goal region; red 0; reset on the step whose
episode ended; success, the step's info["success"]. The first reset uses the run's game
seed and later episodes continue the env's own stream, as GoalVectorEnv's do, so a tabular
and a deep run of one seed see the same first goal and start.

Decisions:

- Observations are not normalised (no VecNormalize, unlike WaterWorld): HER relabels the
  desired goal with achieved goals drawn from the buffer, and a running normaliser over
  the dict would have to be shared between keys to keep goal and position comparable;
  PointMaze's values are already of order one (positions within a few metres, speeds
  within +-5 m/s).
- The lifelong protocol (one life, no time limit) and HER: sb3's HerReplayBuffer relabels
  within an episode, and an episode's transitions can be sampled only once it has ended
  (`_compute_episode_length` runs on `done`; before it `sample` raises "Unable to sample
  before the end of the first episode"). A life that never ends would never be sampled.
  So, for HER only, `VirtualEpisodes` cuts the life into virtual episodes of the map's
  standard episode length (UMaze 300): on their last step sb3 sees `truncated` (a time
  limit, so it bootstraps through it, handle_timeout_termination) and its reset returns
  the current observation without touching the env. The env, the recorded steps and the
  Trace's reset column are those of the one life; only HER's bookkeeping sees the cuts,
  and its "future" goals come from the same virtual episode. Without HER, nothing is cut.
- Repeatability: sb3 seeds its own global numpy, random and torch generators from the
  learner seed at construction (HerReplayBuffer samples with np.random), and a worker
  trains its runs one after the other on one torch thread, so a run's bytes repeat.
"""

from __future__ import annotations

import time
from typing import TYPE_CHECKING

import gymnasium
import numpy as np
from gymnasium import spaces

from shepherd.agents.compute import ComputeMeter
from shepherd.env.goal.task import GoalTask
from shepherd.env.goal.vector import forces

if TYPE_CHECKING:
    from shepherd.agents.deep import DeepSettings


class DiscreteForces(gymnasium.ActionWrapper):
    """The 2D + 1 discrete actions of the tabular agents as the env's (D,) force
    (`shepherd.env.goal.vector.forces`: D = 2: 0 is -y, 1 is -x, 2 is +x, 3 is +y, 4 none), and
    with `brake` the brake, 2D + 1, against the velocity of the last observation."""

    def __init__(self, env: gymnasium.Env, force: float = 1.0, brake: bool = False):
        super().__init__(env)
        self.dims, self.force, self.brake = env.action_space.shape[0], float(force), brake
        self.action_space = spaces.Discrete(2 * self.dims + 1 + int(brake))
        self._velocity = np.zeros((1, self.dims))

    def _seen(self, obs):
        self._velocity = np.asarray(obs["observation"][self.dims : 2 * self.dims])[None]
        return obs

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        return self._seen(obs), info

    def step(self, action):
        obs, reward, terminated, truncated, info = super().step(action)
        return self._seen(obs), reward, terminated, truncated, info

    def action(self, action):
        velocity = self._velocity if self.brake else None
        push = forces(np.reshape(action, 1), self.dims, self.force, velocity)[0]  # (D,)
        return push.astype(self.env.action_space.dtype)


class ScaledForce(gymnasium.ActionWrapper):
    """A continuous (D,) action in [-1, 1]^D times `force` (env.force: a share of the full
    force), so SAC's strongest push is as strong as a discrete action's."""

    def __init__(self, env: gymnasium.Env, force: float):
        super().__init__(env)
        self.force = float(force)

    def action(self, action):
        return (self.force * np.asarray(action)).astype(self.env.action_space.dtype)


class GoalRecorder(gymnasium.Wrapper):
    """Records each step's reward, green, red, episode restart and success into (T,)
    arrays, the first T only (GoalVectorEnv's per-step meaning, see the module).

    The first reset uses the game seed whatever seed sb3 passes (sb3 reseeds its env with
    the learner's seed); later resets pass seed=None, continuing the env's stream.
    """

    def __init__(self, env: gymnasium.Env, game_seed: int, steps: int):
        super().__init__(env)
        self.game_seed, self.steps, self.t = game_seed, steps, 0
        self.reward = np.zeros(steps, np.float32)
        self.green = np.zeros(steps, np.int8)
        self.red = np.zeros(steps, np.int8)  # a goal task has no bad goals
        self.redealt = np.zeros(steps, bool)
        self.success = np.zeros(steps, bool)
        self.compute = ComputeMeter(steps)  # the learner's CPU time apart from the env's
        self._started = False
        self._inside = False  # within the goal region after the last step (or restart)

    def reset(self, *, seed=None, options=None):
        seed = None if self._started else self.game_seed
        self._started = True
        self.compute.start()
        began = time.process_time()
        obs, info = self.env.reset(seed=seed, options=options)
        self.compute.env_reset(time.process_time() - began)
        self._inside = bool(info.get("success", False))
        return obs, info

    def step(self, action):
        self.compute.env_started()
        obs, reward, terminated, truncated, info = self.env.step(action)
        self.compute.env_stopped()
        success = bool(info["success"])
        if self.t < self.steps:
            self.reward[self.t], self.success[self.t] = reward, success
            self.green[self.t] = success and not self._inside
            self.redealt[self.t] = terminated or truncated  # sb3 resets it next
        self._inside = success
        self.t += 1
        return obs, reward, terminated, truncated, info


class VirtualEpisodes(gymnasium.Wrapper):
    """Cuts one never-ending life into episodes of `length` steps for HER's buffer only:
    the length-th step of each says truncated, and the reset sb3 then calls hands back
    that step's observation without resetting the env (see the module)."""

    def __init__(self, env: gymnasium.Env, length: int):
        super().__init__(env)
        self.length, self.n, self._held = int(length), 0, None

    def reset(self, *, seed=None, options=None):
        self.n = 0
        if self._held is not None:  # a virtual cut: the life goes on from where it is
            held, self._held = self._held, None
            return held
        return self.env.reset(seed=seed, options=options)

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        self.n += 1
        if self.n >= self.length and not (terminated or truncated):
            truncated, self._held = True, (obs, dict(info))
        return obs, reward, terminated, truncated, info


def virtual_length(task: GoalTask) -> int | None:
    """The virtual episode length of a HER run on `task`: the map's standard episode
    length in the lifelong protocol, else None (the env's episodes are real)."""
    return task.standard_steps if task.lifelong else None


def make_goal_recorder(settings: DeepSettings, task: GoalTask, seed: int, steps: int, wrap=None):
    """(the single env sb3 steps, its GoalRecorder): `task`'s env (wrapped by `wrap(env)`
    if given: its task events), its forces discrete for dqn/ppo, recorded, cut into
    virtual episodes for HER in lifelong."""
    from shepherd.env.goal.pointmaze import make_goal_env

    single = make_goal_env(task)
    if wrap is not None:
        single = wrap(single)
    from shepherd.agents.deep import DEEP

    if DEEP[settings.kind].discrete:
        single = DiscreteForces(single, task.force, task.brake)
    elif task.force != 1.0:  # SAC's push in [-1, 1]^D, scaled to env.force at most
        single = ScaledForce(single, task.force)
    recorder = GoalRecorder(single, seed, steps)
    length = virtual_length(task) if settings.her else None
    return (recorder if length is None else VirtualEpisodes(recorder, length)), recorder


def run_goal(
    settings: DeepSettings,
    task: GoalTask,
    seed: int,
    steps: int,
    progress=None,
    wrap=None,
    watch=None,
) -> GoalRecorder:
    """Train one dqn/ppo/sac run for `steps` steps of goal task `task` (unnormalised dict
    observations, see the module; `wrap` as `make_goal_recorder`'s); the GoalRecorder
    holds the steps; `watch` as `shepherd.agents.deep._stop_callback`'s."""
    import torch
    from stable_baselines3.common.vec_env import DummyVecEnv

    from shepherd.agents.deep import _stop_callback, build_model

    torch.set_num_threads(1)  # one core per worker; also makes CPU training repeatable
    outer, recorder = make_goal_recorder(settings, task, seed, steps, wrap)
    model = build_model(settings, DummyVecEnv([lambda: outer]), seed, policy="MultiInputPolicy")
    model.learn(total_timesteps=steps, callback=_stop_callback(recorder, progress, watch))
    if recorder.t < steps:
        raise RuntimeError(f"sb3 stopped after {recorder.t} of {steps} steps")
    return recorder
