"""Why shepherd/harness/pool.py is not loky (joblib's executor): one killed worker.

Run: python bench/loky_pool.py (needs `pip install loky`). Two workers each hold a long
task and a third task waits; one worker is SIGKILLed (as the OOM killer would). pool.py
loses only the killed worker's batch (tests/harness/test_sweep.py,
test_a_worker_killed_mid_sweep_fails_its_batch_and_the_sweep_goes_on). loky 3.7 marks the
executor broken: every running and queued future fails with TerminatedWorkerError, the
live worker's batch included, so one OOM kill would cost every batch in flight.
"""

from __future__ import annotations

import os
import signal
import time


def hold(seconds: float) -> int:
    time.sleep(seconds)
    return os.getpid()


def pid() -> int:
    return os.getpid()


def main() -> None:
    from loky import get_reusable_executor

    executor = get_reusable_executor(max_workers=2, timeout=60)
    pids: set[int] = set()
    while len(pids) < 2:  # both workers started
        pids |= {f.result() for f in [executor.submit(pid) for _ in range(8)]}
    tasks = (("long on worker A", 6), ("long on worker B", 6), ("queued", 1))
    futures = {name: executor.submit(hold, seconds) for name, seconds in tasks}
    time.sleep(1.0)
    os.kill(min(pids), signal.SIGKILL)
    for name, future in futures.items():
        try:
            future.result(timeout=20)
            print(f"{name}: finished")
        except Exception as err:  # loky: TerminatedWorkerError for all three
            print(f"{name}: lost ({type(err).__name__})")
    executor.shutdown(wait=True, kill_workers=True)


if __name__ == "__main__":
    main()
