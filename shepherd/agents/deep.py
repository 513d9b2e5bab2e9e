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
from shepherd.agents.egocentric import OBSERVATIONS, EgocentricObservation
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
#: sb3's goal selection strategies (stable_baselines3.her.goal_selection_strategy).
HER_STRATEGIES = ("future", "final", "episode")
#: HerReplayBuffer arguments shepherd sets itself (sb3 passes them, or they are the env's).
HER_OWN_KWARGS = ("buffer_size", "observation_space", "action_space", "env", "device", "n_envs")
DEFAULT_NET_ARCH = [64, 64]
INSTALL_HINT = "pip install torch==2.13.0 stable-baselines3 (CPU build), or pip install '.[deep]'"


def require_sb3(kind: str = "dqn, ppo and sac", where: str = ""):
    """The stable_baselines3 module, or ValueError naming the kind, the composition
    (`where`, e.g. "(composition sac_her)") and the install command (the checks turn
    ValueErrors into ConfigErrors)."""
    try:
        import stable_baselines3
        import torch  # noqa: F401
    except ImportError:
        raise ValueError(
            f"agent.kind {kind} {where}{' ' if where else ''}needs the deep extra (torch and "
            f"stable-baselines3): {INSTALL_HINT}"
        ) from None
    return stable_baselines3


#: sb3 constructor arguments a config may not set in agent.sb3_kwargs, and why. The run's
#: files are all under out= and its bytes repeat; these would break one or the other (or,
#: for classes, cannot be given in a config at all). shepherd's own (seed, verbose, ...)
#: are refused by `check_deep` as not passed through.
REFUSED_SB3_KWARGS = {
    "tensorboard_log": "it writes TensorBoard logs to a folder of its own, outside out=",
    "device": "shepherd trains on the CPU, one torch thread per worker, so runs repeat",
    "replay_buffer_class": "it takes a Python class, which a config cannot give",
    "rollout_buffer_class": "it takes a Python class, which a config cannot give",
    "_init_setup_model": "a run needs sb3 to set its model up",
}
#: sb3_kwargs that are keyword arguments of the buffer; sb3 passes the buffer its device.
BUFFER_KWARGS = ("replay_buffer_kwargs", "rollout_buffer_kwargs")


def check_sb3_kwargs(spec: dict, where: str) -> None:
    """Refuse agent.sb3_kwargs that choose paths or devices (REFUSED_SB3_KWARGS) or hold
    an inf or NaN; needs no sb3, so a bad key is named even without the deep extra."""
    kwargs = spec["sb3_kwargs"] or {}
    for key, why in REFUSED_SB3_KWARGS.items():
        if key in kwargs:
            raise ValueError(f"agent.sb3_kwargs.{key} {where} cannot be set: {why}")
    for key in BUFFER_KWARGS:
        inner = kwargs.get(key)
        if inner is not None and not isinstance(inner, dict):
            raise ValueError(
                f"agent.sb3_kwargs.{key} {where} must be a mapping of the "
                f"buffer's arguments, got {inner!r}"
            )
        if inner and "device" in inner:
            raise ValueError(
                f"agent.sb3_kwargs.{key}.device {where} cannot be set: "
                f"{REFUSED_SB3_KWARGS['device']}"
            )
    bad = next(_non_finite(kwargs, "agent.sb3_kwargs"), None)
    if bad is not None:
        raise ValueError(f"{bad[0]} {where} must be a finite number, got {bad[1]!r}")


def _non_finite(value, key: str):
    """(key, value) of every inf or NaN float inside `value` (mappings and lists walked)."""
    if isinstance(value, dict):
        for k, v in value.items():
            yield from _non_finite(v, f"{key}.{k}")
    elif isinstance(value, (list, tuple)):
        for i, v in enumerate(value):
            yield from _non_finite(v, f"{key}[{i}]")
    elif isinstance(value, float) and not np.isfinite(value):
        yield key, value


def sb3_class(kind: str, where: str = ""):
    """sb3's class of a deep kind."""
    return getattr(require_sb3(kind, where), DEEP[kind].sb3)


def check_deep(spec: dict, where: str) -> None:
    """Check a dqn/ppo/sac composition's deep keys (and that sb3 is there) without training."""
    lr = spec["learning_rate"]
    if lr is not None and (isinstance(lr, bool) or not isinstance(lr, (int, float)) or lr <= 0):
        raise ValueError(
            f"agent.learning_rate {where} must be a positive number or "
            f"null (the kind's default), got {lr!r}"
        )
    arch = spec["net_arch"]
    if arch is not None and (
        not arch or any(isinstance(n, bool) or not isinstance(n, int) or n < 1 for n in arch)
    ):
        raise ValueError(
            f"agent.net_arch {where} must list positive layer widths, "
            f"e.g. [64, 64], or be null; got {arch!r}"
        )
    observation = spec.get("observation", "raw")
    if observation not in OBSERVATIONS:
        raise ValueError(
            f"agent.observation {where} must be one of {', '.join(OBSERVATIONS)}; "
            f"got {observation!r}"
        )
    if spec.get("her") and spec["kind"] not in HER_KINDS:
        raise ValueError(
            f"agent.her {where} needs a replay buffer: kinds {', '.join(HER_KINDS)} take it, "
            f"{spec['kind']} is on-policy (set agent.her=false)"
        )
    check_sb3_kwargs(spec, where)
    # the checks above need no sb3: they name a bad key without it
    cls = sb3_class(spec["kind"], where)
    allowed = (
        set(inspect.signature(cls.__init__).parameters)
        - {"self", "policy", "env"}
        - {"seed", "verbose", "learning_rate", "gamma", "policy_kwargs"}
        - set(REFUSED_SB3_KWARGS)
    )
    unknown = sorted(set(spec["sb3_kwargs"] or {}) - allowed)
    if unknown:
        raise ValueError(
            f"agent.sb3_kwargs {where}: {unknown} are not {cls.__name__} "
            f"arguments shepherd passes through; allowed: {sorted(allowed)}"
        )
    if spec.get("her"):
        _check_her_kwargs((spec["sb3_kwargs"] or {}).get("replay_buffer_kwargs") or {}, where)


def _check_her_kwargs(kwargs: dict, where: str) -> None:
    """agent.sb3_kwargs.replay_buffer_kwargs of a HER run: HerReplayBuffer's own arguments,
    a known strategy and a positive n_sampled_goal."""
    from stable_baselines3 import HerReplayBuffer

    key = "agent.sb3_kwargs.replay_buffer_kwargs"
    allowed = set(inspect.signature(HerReplayBuffer.__init__).parameters) - {"self"}
    allowed -= set(HER_OWN_KWARGS)
    unknown = sorted(set(kwargs) - allowed)
    if unknown:
        raise ValueError(
            f"{key} {where}: {unknown} are not HerReplayBuffer arguments shepherd passes "
            f"through; allowed: {sorted(allowed)}"
        )
    strategy = kwargs.get("goal_selection_strategy", HER_DEFAULTS["goal_selection_strategy"])
    if strategy not in HER_STRATEGIES:
        raise ValueError(
            f"{key}.goal_selection_strategy {where} must be one of "
            f"{', '.join(HER_STRATEGIES)}; got {strategy!r}"
        )
    n = kwargs.get("n_sampled_goal", HER_DEFAULTS["n_sampled_goal"])
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ValueError(f"{key}.n_sampled_goal {where} must be an integer >= 1, got {n!r}")


def learning_starts(spec: dict) -> int:
    """The step after which an off-policy run first trains: sb3_kwargs', else shepherd's
    DQN default or sb3's own."""
    kwargs = spec["sb3_kwargs"] or {}
    if "learning_starts" in kwargs:
        return kwargs["learning_starts"]  # as written: the checks name a non-integer
    if "learning_starts" in DEEP[spec["kind"]].defaults:
        return DEEP[spec["kind"]].defaults["learning_starts"]
    default = inspect.signature(sb3_class(spec["kind"]).__init__).parameters["learning_starts"]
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


def build_model(spec: dict, venv, seed: int, policy: str = "MlpPolicy"):
    """The sb3 model of a deep spec on `venv` (defaults: see AgentConfig); policy
    "MultiInputPolicy" for the dict observations of goal tasks. With agent.her, a
    HerReplayBuffer (HER_DEFAULTS under sb3_kwargs.replay_buffer_kwargs)."""
    require_sb3()
    from stable_baselines3.common.logger import Logger

    kind = spec["kind"]
    common = dict(
        learning_rate=spec["learning_rate"] or DEFAULT_LEARNING_RATE[kind],
        gamma=spec["gamma"],
        seed=learner_seed(seed),
        device="cpu",
        verbose=0,
        policy_kwargs=dict(net_arch=list(spec["net_arch"] or DEFAULT_NET_ARCH)),
    )
    kwargs = dict(spec["sb3_kwargs"] or {})
    deep = DEEP[kind]  # shepherd's defaults (DQN's), then the config's over them
    explores = {deep.epsilon: spec["epsilon"]} if deep.epsilon else {}
    kwargs = {**deep.defaults, **explores, **kwargs}
    if spec.get("her"):
        from stable_baselines3 import HerReplayBuffer

        kwargs["replay_buffer_class"] = HerReplayBuffer
        kwargs["replay_buffer_kwargs"] = {**HER_DEFAULTS, **kwargs.get("replay_buffer_kwargs", {})}
    model = sb3_class(kind)(policy, venv, **common, **kwargs)
    # a logger with no outputs: sb3's default makes an (empty) folder $TMPDIR/SB3-<time>
    # per learn(), outside out=; the run records its steps itself
    model.set_logger(Logger(folder=None, output_formats=[]))
    return model


def run_one(
    spec: dict, rules: Rules, seed: int, steps: int, progress=None, wrap=None, watch=None
) -> Recorder:
    """Train one dqn/ppo run for `steps` steps on a board of `rules` (wrapped by
    `wrap(env)` if given: its task events); the Recorder holds the steps (goal tasks:
    `shepherd.agents.deep_goal.run_goal`); `watch` as `_stop_callback`'s.

    What the nets see is agent.observation's (`observed_env`).
    """
    import torch

    from shepherd.env.waterworld.envs import WaterWorld

    torch.set_num_threads(1)  # one core per worker; also makes CPU training repeatable
    game = WaterWorld(**rules.arguments(), continuous=True)
    recorder = Recorder(game if wrap is None else wrap(game), seed, steps)
    model = build_model(spec, observed_env(spec, recorder, game.rules), seed)
    model.learn(total_timesteps=steps, callback=_stop_callback(recorder, progress, watch))
    if recorder.t < steps:
        raise RuntimeError(f"sb3 stopped after {recorder.t} of {steps} steps")
    return recorder


def observed_env(spec: dict, recorder: Recorder, rules):
    """The one-env VecEnv sb3 trains on, by agent.observation:

    - raw (the default): the game's observation through sb3's VecNormalize (running mean
      and variance per feature, clipped at 10; rewards left raw), as the raw Box mixes
      pixels, px/s and 0/1 flags;
    - egocentric, egocentric_velocity: `shepherd.agents.egocentric`'s encoding, already
      of order one, so not normalised (a running normaliser would also move the inputs
      under the replay buffer's stored ones). It wraps the Recorder, so the encoding
      counts as the learner's compute, not the game's.
    """
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    observation = spec.get("observation", "raw")
    if observation == "raw":
        return VecNormalize(DummyVecEnv([lambda: recorder]), norm_obs=True, norm_reward=False)
    seen = EgocentricObservation(recorder, rules, velocity=observation == "egocentric_velocity")
    return DummyVecEnv([lambda: seen])
