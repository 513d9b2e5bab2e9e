"""Deep RL baselines: stable-baselines3's DQN and PPO, one continuous WaterWorld per run
(and, with SAC, on goal tasks: shepherd/agents/deep_goal.py).

sb3 learners own their loop (`model.learn`), so they cannot step in lockstep through the
`Agent` interface; instead each run of a batch trains alone on its own board, and a
wrapper records every environment step into the same `Trace` the tabular agents give.
Every step of training is a step of the run: the reward is the online reward while
learning, as for the Ids (sample efficiency, not final performance).

torch and stable-baselines3 are imported only here and only when a deep run is checked
or built, so the core install stays light (`pip install '.[deep]'` adds them).
"""

from __future__ import annotations

import inspect
from dataclasses import dataclass, field

import gymnasium
import numpy as np

from shepherd.agents.compute import ComputeMeter
from shepherd.agents.egocentric import EgocentricObservation
from shepherd.env.view import StepEvents
from shepherd.env.waterworld.rules import Rules


@dataclass(frozen=True)
class DeepKind:
    """One sb3 algorithm as an agent kind: what `build_model` and the checks decide by kind."""

    sb3: str  # its stable_baselines3 class
    learning_rate: float  # Adam's step size while agent.learning_rate is null
    replay: bool  # off-policy, with a replay buffer: takes Hindsight Experience Replay
    discrete: bool  # discrete actions: on goal tasks the tabular agents' pushes (DiscreteForces)
    defaults: dict = field(default_factory=dict)  # shepherd's constructor arguments over sb3's
    epsilon: str | None = None  # the constructor argument agent.epsilon sets, if any


#: shepherd's DQN settings under agent.sb3_kwargs: a replay buffer and target net sized
#: for 10^5-step runs; exploration anneals to the tabular agents' epsilon over the first
#: 10% of the run, as sb3's default
DQN_DEFAULTS = dict(
    buffer_size=100_000,
    learning_starts=1000,
    batch_size=64,
    train_freq=4,
    gradient_steps=1,
    target_update_interval=1000,
    exploration_fraction=0.1,
)
#: The deep kinds (sac on goal tasks only: its continuous push, shepherd/agents/deep_goal.py)
DEEP = {
    "dqn": DeepKind("DQN", 1e-3, True, True, DQN_DEFAULTS, epsilon="exploration_final_eps"),
    "ppo": DeepKind("PPO", 3e-4, False, True),
    "sac": DeepKind("SAC", 3e-4, True, False),
}
DEEP_KINDS = tuple(DEEP)
#: The kinds with a replay buffer, so Hindsight Experience Replay (agent.her).
HER_KINDS = tuple(k for k, deep in DEEP.items() if deep.replay)
#: AgentConfig keys that only deep kinds read (left out of other kinds' specs and hashes);
#: `her` false and `observation` raw leave no trace (kinds.UNSET), so dqn/ppo specs made
#: before them keep theirs.
DEEP_KEYS = ("learning_rate", "net_arch", "sb3_kwargs", "her", "observation")
#: All the keys a dqn/ppo spec keeps (the tabular agents' keys are dropped from it).
DEEP_SPEC_KEYS = ("kind", "name", "gamma", "epsilon") + DEEP_KEYS
#: A sac spec's keys: SAC explores by its entropy bonus, so it has no epsilon.
SAC_SPEC_KEYS = ("kind", "name", "gamma") + DEEP_KEYS
DEFAULT_LEARNING_RATE = {k: deep.learning_rate for k, deep in DEEP.items()}
#: HER's settings unless agent.sb3_kwargs.replay_buffer_kwargs overrides them (sb3's own
#: defaults, and those of the HER paper and RL Zoo's goal tasks).
HER_DEFAULTS = {"n_sampled_goal": 4, "goal_selection_strategy": "future"}
DEFAULT_NET_ARCH = [64, 64]
INSTALL_HINT = "pip install torch==2.13.0 stable-baselines3 (CPU build), or pip install '.[deep]'"


@dataclass(frozen=True)
class DeepSettings:
    """What a deep run trains with, made of its checked spec by the harness
    (`shepherd.harness.kinds.deep.deep_settings`), so the agents read no config:

    - kind: a key of DEEP (dqn, ppo or sac)
    - gamma: the discount
    - epsilon: DQN's final exploration rate (DeepKind.epsilon; PPO's is unused), None for sac
    - learning_rate: Adam's step size; None is the kind's DEFAULT_LEARNING_RATE
    - net_arch: the hidden layer widths; None is DEFAULT_NET_ARCH
    - sb3_kwargs: further sb3 constructor arguments, over shepherd's (DeepKind.defaults)
    - her: Hindsight Experience Replay (kinds with a replay buffer, on goal tasks)
    - observation: what the nets see of WaterWorld, one of egocentric.OBSERVATIONS
    """

    kind: str
    gamma: float
    epsilon: float | None = None
    learning_rate: float | None = None
    net_arch: tuple[int, ...] | None = None
    sb3_kwargs: dict = field(default_factory=dict)
    her: bool = False
    observation: str = "raw"


def require_sb3(kind: str = "dqn, ppo and sac", where: str = ""):
    """The stable_baselines3 module, or ValueError naming the kind, the composition
    (`where`, e.g. "(composition sac_her)") and the install command (the harness's checks,
    `shepherd.harness.kinds.deep.check_deep`, turn it into a ConfigError)."""
    try:
        import stable_baselines3
        import torch  # noqa: F401
    except ImportError:
        raise ValueError(
            f"agent.kind {kind} {where}{' ' if where else ''}needs the deep extra (torch and "
            f"stable-baselines3): {INSTALL_HINT}"
        ) from None
    return stable_baselines3


def sb3_class(kind: str, where: str = ""):
    """sb3's class of a deep kind."""
    return getattr(require_sb3(kind, where), DEEP[kind].sb3)


def learning_starts(settings: DeepSettings) -> int:
    """The step after which an off-policy run first trains: sb3_kwargs', else shepherd's
    DQN default or sb3's own."""
    kwargs, deep = settings.sb3_kwargs, DEEP[settings.kind]
    if "learning_starts" in kwargs:
        return kwargs["learning_starts"]  # as written: the harness's checks name a non-integer
    if "learning_starts" in deep.defaults:
        return deep.defaults["learning_starts"]
    default = inspect.signature(sb3_class(settings.kind).__init__).parameters["learning_starts"]
    return int(default.default)


def learner_seed(seed: int) -> int:
    """The sb3 `seed=` of run `seed`: the agent stream's first word (the game uses the seed
    itself, as for every agent), so learner and board never share a stream."""
    from shepherd.agents.base import agent_seed_sequence

    return int(agent_seed_sequence(seed).generate_state(1)[0])


class Recorder(gymnasium.Wrapper):
    """Records each step's reward, catches and re-deal into (T,) arrays, the first T only.

    The first reset deals the board of the run's game seed, whatever seed sb3 passes (sb3
    reseeds its env with the learner's seed). The continuous game never ends, so sb3
    resets it only once; the re-deal after a cleared board is an ordinary transition for
    the nets (the tabular agents skip it; re-deals are rare).
    """

    def __init__(self, env: gymnasium.Env, game_seed: int, steps: int):
        super().__init__(env)
        self.game_seed, self.steps, self.t = game_seed, steps, 0
        self.reward = np.zeros(steps, np.float32)
        self.green = np.zeros(steps, np.int8)
        self.red = np.zeros(steps, np.int8)
        self.redealt = np.zeros(steps, bool)
        self.compute = ComputeMeter(steps)  # the learner's CPU time apart from the game's
        self._dealt = False

    def reset(self, *, seed=None, options=None):
        if self._dealt:
            raise RuntimeError("a continuous WaterWorld run is dealt once")
        self._dealt = True
        self.compute.start()
        return self.env.reset(seed=self.game_seed, options=options)

    def step(self, action):
        self.compute.env_started()
        obs, reward, terminated, truncated, info = self.env.step(action)
        self.compute.env_stopped()
        if self.t < self.steps:
            events = StepEvents.from_info(info)  # catches and re-deal, as run_batch reads them
            self.reward[self.t], self.green[self.t], self.red[self.t], self.redealt[self.t] = (
                reward,
                events.good,
                events.bad,
                events.reset,
            )
        self.t += 1
        return obs, reward, terminated, truncated, info


def _stop_callback(recorder: Recorder, progress, watch=None):
    """An sb3 callback that ends learning once the run's T steps are recorded (PPO would
    otherwise finish its rollout past T), reports progress every 1,000 steps and calls
    `watch(recorder)` every `watch.every` recorded steps (live tracking)."""
    from stable_baselines3.common.callbacks import BaseCallback

    class Stop(BaseCallback):
        def _on_step(self) -> bool:
            if progress is not None and recorder.t % 1000 == 0:
                progress(1000)
            if watch is not None and recorder.t % watch.every == 0:
                watch(recorder)
            return recorder.t < recorder.steps

    return Stop()


def build_model(settings: DeepSettings, venv, seed: int, policy: str = "MlpPolicy"):
    """The sb3 model of a deep run's settings on `venv` (defaults: see AgentConfig); policy
    "MultiInputPolicy" for the dict observations of goal tasks. With agent.her, a
    HerReplayBuffer (HER_DEFAULTS under sb3_kwargs.replay_buffer_kwargs)."""
    require_sb3()
    from stable_baselines3.common.logger import Logger

    kind = settings.kind
    common = dict(
        learning_rate=settings.learning_rate or DEFAULT_LEARNING_RATE[kind],
        gamma=settings.gamma,
        seed=learner_seed(seed),
        device="cpu",
        verbose=0,
        policy_kwargs=dict(net_arch=list(settings.net_arch or DEFAULT_NET_ARCH)),
    )
    kwargs = dict(settings.sb3_kwargs)
    deep = DEEP[kind]  # shepherd's defaults (DQN's), then the config's over them
    explores = {deep.epsilon: settings.epsilon} if deep.epsilon else {}
    kwargs = {**deep.defaults, **explores, **kwargs}
    if settings.her:
        from stable_baselines3 import HerReplayBuffer

        kwargs["replay_buffer_class"] = HerReplayBuffer
        kwargs["replay_buffer_kwargs"] = {**HER_DEFAULTS, **kwargs.get("replay_buffer_kwargs", {})}
    model = sb3_class(kind)(policy, venv, **common, **kwargs)
    # a logger with no outputs: sb3's default makes an (empty) folder $TMPDIR/SB3-<time>
    # per learn(), outside out=; the run records its steps itself
    model.set_logger(Logger(folder=None, output_formats=[]))
    return model


def run_one(
    settings: DeepSettings,
    rules: Rules,
    seed: int,
    steps: int,
    progress=None,
    wrap=None,
    watch=None,
) -> Recorder:
    """Train one dqn/ppo run for `steps` steps on a board of `rules` (wrapped by
    `wrap(env)` if given: its task events); the Recorder holds the steps (goal tasks:
    `shepherd.agents.deep_goal.run_goal`); `watch` as `_stop_callback`'s.

    What the nets see is `settings.observation`'s (`observed_env`).
    """
    import torch

    from shepherd.env.waterworld.envs import WaterWorld

    torch.set_num_threads(1)  # one core per worker; also makes CPU training repeatable
    game = WaterWorld(**rules.arguments(), continuous=True)
    recorder = Recorder(game if wrap is None else wrap(game), seed, steps)
    model = build_model(settings, observed_env(settings, recorder, game.rules), seed)
    model.learn(total_timesteps=steps, callback=_stop_callback(recorder, progress, watch))
    if recorder.t < steps:
        raise RuntimeError(f"sb3 stopped after {recorder.t} of {steps} steps")
    return recorder


def observed_env(settings: DeepSettings, recorder: Recorder, rules):
    """The one-env VecEnv sb3 trains on, by `settings.observation`:

    - raw (the default): the game's observation through sb3's VecNormalize (running mean
      and variance per feature, clipped at 10; rewards left raw), as the raw Box mixes
      pixels, px/s and 0/1 flags;
    - egocentric, egocentric_velocity: `shepherd.agents.egocentric`'s encoding, already
      of order one, so not normalised (a running normaliser would also move the inputs
      under the replay buffer's stored ones). It wraps the Recorder, so the encoding
      counts as the learner's compute, not the game's.
    """
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    observation = settings.observation
    if observation == "raw":
        return VecNormalize(DummyVecEnv([lambda: recorder]), norm_obs=True, norm_reward=False)
    seen = EgocentricObservation(recorder, rules, velocity=observation == "egocentric_velocity")
    return DummyVecEnv([lambda: seen])
