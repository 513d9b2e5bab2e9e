"""The compute a learner spends apart from its env: process CPU seconds per window of steps.

A run's loop (`shepherd.harness.runner.run_batch`, or sb3's, through the deep recorders)
brackets each env step with `env_started` / `env_stopped`; everything else the process does
between two window ends (act, learn, sb3's gradient steps and replay sampling) is the
agent's. CPU time (`time.process_time`), not wall time, so another program on the machine
does not inflate it; it still varies by machine, so it is recorded beside a run, never in
its identity or hash. A batch of E lockstep runs is metered once and each run is given 1/E.
"""

from __future__ import annotations

import time

import numpy as np

#: steps per window of the recorded compute
WINDOW = 1000


class ComputeMeter:
    """CPU seconds of the agent and of the env per window of `window` steps, (W,) each,
    W = ceil(steps / window); the last window may be short. Steps past `steps` are not
    metered (PPO may step past the end of its run)."""

    def __init__(self, steps: int, window: int = WINDOW):
        self.steps, self.window = int(steps), int(window)
        count = -(-self.steps // self.window)
        self.agent = np.zeros(count)
        self.env = np.zeros(count)
        self.t = 0
        self._mark = self._started = None

    def start(self) -> None:
        """Open the first window (after the learner is built: its construction is not a
        step's compute)."""
        if self._mark is None:
            self._mark = time.process_time()

    def env_started(self) -> None:
        self.start()
        self._started = time.process_time()

    def env_stopped(self) -> None:
        """One env step done: its CPU time is the env's; at a window's end the rest of the
        window's CPU time is the agent's."""
        now = time.process_time()
        if self.t >= self.steps or self._started is None:
            return
        index = self.t // self.window
        self.env[index] += now - self._started
        self._started = None
        self.t += 1
        if self.t % self.window == 0 or self.t == self.steps:
            self.agent[index] = max(0.0, now - self._mark - self.env[index])
            self._mark = now

    def env_reset(self, seconds: float) -> None:
        """An episode restart's CPU seconds, the env's, in the current window."""
        if self.t < self.steps:
            self.env[self.t // self.window] += seconds

    def record(self, runs: int = 1) -> dict:
        """What _run.json keeps (`compute`): per-run seconds (a batch's shared by its
        `runs` lockstep runs), the window, and the machine that measured them."""
        return {
            "window": self.window,
            "agent_cpu_seconds": [round(float(s) / runs, 6) for s in self.agent],
            "env_cpu_seconds": [round(float(s) / runs, 6) for s in self.env],
            "runs_in_batch": int(runs),
            "clock": "process CPU time",
            "machine": machine(),
        }


def machine() -> dict:
    """The CPU that measured a run's compute: its model name, logical cores, and the torch
    threads a deep learner trained on (None where torch is not loaded)."""
    import os
    import platform
    import sys

    model = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as info:
            names = [line.split(":", 1)[1].strip() for line in info if "model name" in line]
        model = names[0] if names else model
    except OSError:
        pass
    torch = sys.modules.get("torch")
    return {
        "cpu": model,
        "logical_cores": os.cpu_count(),
        "torch_threads": torch.get_num_threads() if torch is not None else None,
    }
