"""One writer per results folder: an exclusive OS lock on <folder>/.lock.

A sweep holds it from planning to its report, `shepherd-report` while it writes. The lock
is `flock`'s, so it dies with the process that holds it: a killed sweep never blocks the
next one. The file stays (removing it would race with the next locker) and names its
holder, so a refused command can say who has the folder.
"""

from __future__ import annotations

import errno
import json
import os
import socket
import sys
import time
from contextlib import contextmanager
from pathlib import Path

from shepherd.harness.store import StoreError

LOCK_NAME = ".lock"
_HELD: dict[str, list] = {}  # realpath -> [fd, depth]: this process's locks, re-entrant


class FolderBusy(StoreError):
    """Another process holds the folder's lock; the message names it."""


def _holder(fd: int) -> str:
    try:
        info = json.loads(os.pread(fd, 4096, 0).decode() or "{}")
    except (OSError, ValueError):
        info = {}
    if not isinstance(info, dict) or "pid" not in info:
        return "another process"
    return (
        f"{info.get('command', 'a process')} (pid {info['pid']} on host "
        f"{info.get('host', '?')}, since {info.get('since', '?')})"
    )


def _open(folder: Path) -> int:
    try:
        folder.mkdir(parents=True, exist_ok=True)
        return os.open(folder / LOCK_NAME, os.O_RDWR | os.O_CREAT, 0o644)
    except OSError as err:
        raise StoreError(f"{folder} is not a writable folder ({err.strerror})") from None


@contextmanager
def folder_lock(folder: Path, command: str):
    """Hold the exclusive lock of `folder` (created if missing) for the `with` block.

    Raises:
        FolderBusy: another process holds it (at once, never waits).
        StoreError: the folder cannot be created or written.
    """
    import fcntl

    folder = Path(folder)
    key = os.path.realpath(folder)
    if key in _HELD:  # this process has it already (a sweep's own report)
        _HELD[key][1] += 1
        try:
            yield
        finally:
            _HELD[key][1] -= 1
        return
    fd = _open(folder)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError as err:
        holder = _holder(fd)
        os.close(fd)
        if err.errno in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
            raise FolderBusy(
                f"{folder} is in use by {holder}: one sweep or report per "
                "results folder at a time; wait for it, or choose another "
                "folder"
            ) from None
        raise StoreError(f"cannot lock {folder / LOCK_NAME} ({err.strerror})") from None
    try:
        info = {
            "pid": os.getpid(),
            "host": socket.gethostname(),
            "command": command,
            "argv": sys.argv,
            "since": time.strftime("%Y-%m-%d %H:%M:%S"),
        }
        os.ftruncate(fd, 0)
        os.pwrite(fd, json.dumps(info).encode(), 0)
        _HELD[key] = [fd, 1]
        yield
    finally:
        _HELD.pop(key, None)
        os.close(fd)  # releases the lock
