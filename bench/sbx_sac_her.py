"""SAC+HER on PointMaze UMaze with stable-baselines3 (torch) against sbx (sbx-rl, the JAX
port of sb3 by its maintainers): ms per env step and bit-for-bit repeatability.

Not part of the project: sbx is not a dependency. It needs its own venv, e.g.
    python -m venv /tmp/sbxvenv && /tmp/sbxvenv/bin/pip install sbx-rl==0.28.0
    /tmp/sbxvenv/bin/pip install torch==2.13.0 --index-url <CPU wheels>  # sbx pulls CUDA torch
    /tmp/sbxvenv/bin/pip install -e '.[maze]'
Run: /tmp/sbxvenv/bin/python bench/sbx_sac_her.py [--steps 2000] [--core N] [--unpinned-steps 100]
(one process at a time, in the order sb3, sbx, sbx, sb3 so that drift on a shared machine
falls on both; `--lib sb3|sbx` runs one and prints its figures as JSON).

Both train conf/agent/sac_her.yaml's settings through the project's own env and model code
(shepherd.agents.deep_goal.make_goal_recorder and shepherd.agents.deep.build_model; for sbx
build_model's class is swapped for sbx.SAC, so every constructor argument is the same): net_arch
[256, 256, 256] for actor and both critics, gamma 0.95, learning_rate 1e-3, buffer 10^6, batch
256, learning_starts 1000, tau 0.05, train_freq 1, gradient_steps 1, ent_coef auto, HER
n_sampled_goal 4 strategy future, MultiInputPolicy on the dict observation (sbx concatenates
its keys, as sb3's CombinedExtractor does), seed 0; one torch thread, XLA on one thread
(XLA_FLAGS below), and each run pinned to one core (--core; default the first the script may
use, -1 none). Last, a short run of each unpinned, against the pinned one's actions.

The figure is the mean wall time (and process CPU time) per env step, training included, of
the steps after learning_starts + 2: the first two steps that act through the policy and
train hold the first predict's and train step's compile (JAX's, reported apart, with the
compile time JAX itself logs). Repeatability: the two runs of each library are fresh
processes with the same seed; the script compares their actions (every step) and their
learned parameters (actor, critics, target critics, entropy coefficient) byte for byte.

Result on the project's 2-core machine (Python 3.11, torch 2.13.0+cpu, sb3 2.9.2, sbx-rl 0.28.0,
jax/jaxlib 0.10.2, flax 0.12.8, optax 0.2.9, tfp-nightly 0.26.0.dev20261208), shared with
other jobs (load 2.3-3.5 on 2 cores, docs/config.md's 30 ms for sb3 is from a quieter day),
--steps 2000, each run pinned to one core; two runs of the script (core 1, then core 0):

    sb3  79.5, 85.6 | 84.7, 80.1 ms/step (CPU 78.1, 84.1 | 79.2, 76.1): mean 82.5 (CPU 79.4)
    sbx  52.4, 51.3 | 65.8, 52.2 ms/step (CPU 51.9, 50.7 | 53.3, 50.2): mean 55.4 (CPU 51.5)
    sbx 1.49x faster by wall time (1.59x and 1.40x per script run), 1.54x by CPU time.
    JAX compiles 7.4-8.5 s while the model is built and 7.8-9.0 s at the first predict and
    train step (16-17 s a run, about 300 of its steps; nothing compiles later); sb3's first
    train step takes 0.1 s.
    Same seed twice, fresh processes: sb3 identical, actions (3,000 steps) and parameters;
    sbx identical too, and the same bytes pinned to core 0 as to core 1.

But sbx's bytes depend on how many cores the process may use: pinned to core 0 or to core 1
its runs agree, and unpinned (2 cores) they differ from the pinned ones from step 1004 on,
the third after training starts (by 2.4e-7 there, then the runs part), although XLA_FLAGS
asks for one thread (also with --xla_cpu_use_xnnpack=false, --xla_cpu_use_onednn=false or
--xla_cpu_strict_dot_conv_math=true; plain sbx SAC on Pendulum-v1 shows the same). Unpinned
sbx also uses more than one core (CPU 59 against 43 ms wall). sb3 gives the same bytes pinned
and unpinned. So sbx's runs repeat only where every run sees the same number of cores.

Where sb3's step goes (cProfile of 300 training steps, pinned): train() 89% (autograd backward
41%, the nets' forward 28%, Adam 7%, HER sampling 2.5%), collecting the step 11% (the policy's
predict 3%, the MuJoCo env about 1.5%): the torch update is the cost, as sbx's gain says.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import asdict
from pathlib import Path

# before jax is imported anywhere: XLA's CPU backend on one thread, as torch gets
XLA_ONE_THREAD = "--xla_cpu_multi_thread_eigen=false intra_op_parallelism_threads=1"
ORDER = ("sb3", "sbx", "sbx", "sb3")


def digest(arrays) -> str:
    """sha256 of the arrays' bytes, in order (first 16 hex digits)."""
    import numpy as np

    h = hashlib.sha256()
    for a in arrays:
        a = np.ascontiguousarray(np.asarray(a))
        h.update(str((a.dtype, a.shape)).encode())
        h.update(a.tobytes())
    return h.hexdigest()[:16]


def parameters(model, lib: str) -> list:
    """The learned arrays: actor, critics, target critics, log entropy coefficient."""
    if lib == "sb3":
        state = model.policy.state_dict()
        return [state[k].numpy() for k in sorted(state)] + [model.log_ent_coef.detach().numpy()]
    import jax

    policy = model.policy
    trees = (
        policy.actor_state.params,
        policy.qf_state.params,
        policy.qf_state.target_params,
        model.ent_coef_state.params,
    )
    return [jax.device_get(x) for x in jax.tree_util.tree_leaves(trees)]


def run(lib: str, steps: int, seed: int, save: str | None) -> dict:
    """One SAC+HER run of learning_starts + `steps` steps; its timings and digests."""
    import gymnasium
    import numpy as np
    import torch
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.vec_env import DummyVecEnv

    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from deep_goal_speed import preset_spec

    import shepherd.agents.deep as deep
    from shepherd.agents.deep_goal import make_goal_recorder
    from shepherd.harness.envs import goal_task
    from shepherd.harness.kinds.deep import deep_settings
    from shepherd.harness.schema import GoalEnvConfig

    torch.set_num_threads(1)
    compiles = []  # (step at the time, seconds) of each JAX compile stage
    if lib == "sbx":
        import jax.monitoring
        import sbx

        def heard(event: str, duration: float, **_) -> None:
            if event.startswith("/jax/core/compile/"):
                compiles.append((len(marks), duration))

        jax.monitoring.register_event_duration_secs_listener(heard)
        deep.sb3_class = lambda kind, where="": sbx.SAC  # the same kwargs, sbx's class

    class Actions(gymnasium.ActionWrapper):
        """Keeps every action the learner sends (before any force scaling)."""

        def __init__(self, env):
            super().__init__(env)
            self.kept = []

        def action(self, action):
            self.kept.append(np.array(action, np.float32))
            return action

    settings = deep_settings(preset_spec("sac_her"))
    starts = deep.learning_starts(settings)
    total = starts + steps
    env = {**asdict(GoalEnvConfig()), "name": "pointmaze"}  # UMaze, episodic, 300 steps
    keeper = []

    def wrap(single):
        keeper.append(Actions(single))
        return keeper[-1]

    outer, recorder = make_goal_recorder(settings, goal_task(env), seed, total, wrap=wrap)
    marks = []  # (wall, cpu) after each env step's callback
    begin = time.perf_counter()
    model = deep.build_model(settings, DummyVecEnv([lambda: outer]), seed, "MultiInputPolicy")
    built = time.perf_counter() - begin
    built_compile = sum(d for _, d in compiles)

    class Clock(BaseCallback):
        def _on_step(self) -> bool:
            marks.append((time.perf_counter(), time.process_time()))
            return recorder.t < total

    model.learn(total_timesteps=total, callback=Clock())
    wall, cpu = np.array(marks).T  # (total,) each; step t's mark is index t - 1
    # step starts + 1 acts through the policy (its first predict), step starts + 2 follows
    # the first train step: steady from the interval ending at step starts + 3
    dw, dc = np.diff(wall), np.diff(cpu)  # (total - 1,): interval i ends at step i + 2
    steady = slice(starts + 1, None)  # the intervals ending at steps starts + 3 .. total
    late = [d for at, d in compiles if at > starts + 1]  # at: steps done when it compiled
    actions = np.stack(keeper[0].kept)
    if save:
        np.save(save, actions)
    return {
        "lib": lib,
        "steps_timed": int(dw[steady].size),
        "ms_step": 1e3 * float(dw[steady].mean()),
        "ms_step_median": 1e3 * float(np.median(dw[steady])),
        "cpu_ms_step": 1e3 * float(dc[steady].mean()),
        "warmup_ms_step": 1e3 * float(dw[: starts - 1].mean()),  # random actions, no training
        "first_two_s": float(dw[starts - 1 : starts + 1].sum()),  # first predict + first train
        "build_s": built,
        "compile_build_s": built_compile,
        "compile_learn_s": sum(d for _, d in compiles) - built_compile,
        "compile_after_first_steps_s": sum(late),
        "successes": int(recorder.success.sum()),
        "actions": digest([actions]),
        "params": digest(parameters(model, lib)),
    }


def first_difference(a_path: str, b_path: str) -> str:
    """Where two saved action sequences first differ over their common steps, or
    "identical"."""
    import numpy as np

    a, b = np.load(a_path), np.load(b_path)
    n = min(len(a), len(b))
    a, b = a[:n], b[:n]
    if a.tobytes() == b.tobytes():
        return f"identical over {n} steps"
    differ = np.flatnonzero((a != b).any(axis=1))
    return f"first differ at step {int(differ[0]) + 1} (max |diff| {np.abs(a - b).max():.3g})"


def one(lib: str, args, save: str, core: int | None, steps: int) -> dict:
    """One run in a fresh process (pinned to `core` unless None); its figures."""
    command = [sys.executable, __file__, "--lib", lib, "--steps", str(steps)]
    command += ["--seed", str(args.seed), "--save", save]
    if core is not None:
        command += ["--core", str(core)]
    out = subprocess.run(command, check=True, capture_output=True, text=True).stdout
    return {**json.loads(out.strip().splitlines()[-1]), "save": save}


def drive(args) -> None:
    """The four runs in ORDER, one process each, one at a time; their table and checks;
    then, with --unpinned-steps, a short sbx run free to use every core."""
    core = min(os.sched_getaffinity(0)) if args.core is None else args.core
    core = None if core < 0 else core
    results = []
    with tempfile.TemporaryDirectory() as tmp:
        for i, lib in enumerate(ORDER):
            r = one(lib, args, os.path.join(tmp, f"{i}-{lib}.npy"), core, args.steps)
            results.append(r)
            print(
                f"{lib}: {r['ms_step']:6.2f} ms/step (median {r['ms_step_median']:.2f}, "
                f"CPU {r['cpu_ms_step']:.2f}) over {r['steps_timed']} steps; before learning "
                f"{r['warmup_ms_step']:.2f} ms/step; first predict + train {r['first_two_s']:.2f} "
                f"s; built in {r['build_s']:.2f} s; JAX compile {r['compile_build_s']:.2f} s "
                f"building + {r['compile_learn_s']:.2f} s learning "
                f"({r['compile_after_first_steps_s']:.2f} s after the first steps); "
                f"successes {r['successes']}; actions {r['actions']} params {r['params']}",
                flush=True,
            )
        for lib in ("sb3", "sbx"):
            a, b = [r for r in results if r["lib"] == lib]
            same = "identical" if a["params"] == b["params"] else "DIFFERENT"
            actions = first_difference(a["save"], b["save"])
            mean = (a["ms_step"] + b["ms_step"]) / 2
            cpu = (a["cpu_ms_step"] + b["cpu_ms_step"]) / 2
            print(
                f"{lib}: mean {mean:.2f} ms/step ({cpu:.2f} CPU); same seed twice: "
                f"parameters {same}, actions {actions}"
            )
        sb3 = sum(r["ms_step"] for r in results if r["lib"] == "sb3")
        sbx = sum(r["ms_step"] for r in results if r["lib"] == "sbx")
        print(f"sbx speed-up (wall): {sb3 / sbx:.2f}x, pinned to core {core}")
        if args.unpinned_steps and core is not None:
            for lib in ("sb3", "sbx"):
                save = os.path.join(tmp, f"free-{lib}.npy")
                r = one(lib, args, save, None, args.unpinned_steps)
                pinned = next(p for p in results if p["lib"] == lib)
                print(
                    f"{lib} free to use all {os.cpu_count()} cores against pinned: actions "
                    f"{first_difference(pinned['save'], save)}",
                    flush=True,
                )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=2000, help="steps after learning_starts")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--core",
        type=int,
        default=None,
        help="pin runs to this CPU (default: the first; -1: none)",
    )
    parser.add_argument(
        "--unpinned-steps", type=int, default=100, help="then a run of each unpinned (0: none)"
    )
    parser.add_argument("--lib", choices=("sb3", "sbx"), help="one run only, JSON out")
    parser.add_argument("--save", help="(--lib) save the actions here, .npy")
    args = parser.parse_args()
    if args.lib is None:
        drive(args)
        return
    if args.core is not None:
        os.sched_setaffinity(0, {args.core})  # threads made later inherit it
    os.environ["XLA_FLAGS"] = f"{os.environ.get('XLA_FLAGS', '')} {XLA_ONE_THREAD}".strip()
    os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
    print(json.dumps(run(args.lib, args.steps, args.seed, args.save)))


if __name__ == "__main__":
    main()
