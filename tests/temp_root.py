"""Where the tests' tmp_path folders live: in RAM (/dev/shm) when the user has chosen no
place and it has room, else pytest's default (the system temp folder).

A run of the suite writes about 3,000 files (stores, reports, figures), the store syncs
each one (`store_layout._atomic`), and pytest deletes the oldest of its kept base folders
at the end of a session. On a disk mounted with online discard (ext4 `discard`, as on
the machine this suite is timed on), a sync costs about 4 ms and a deleted file about
3.5 ms: about 20 s of a two-minute quick run. On tmpfs both cost microseconds. The tests
check the same bytes either way; PYTEST_DEBUG_TEMPROOT, TMPDIR or --basetemp still choose
another place.
"""

import os
from pathlib import Path

SHM = Path("/dev/shm")
#: what a session keeps there at most: three kept base folders of about 25 MB each, with room
NEED_BYTES = 1 << 30
#: each one, if set, is the user's choice of a temp folder, which wins
CHOSEN = ("PYTEST_DEBUG_TEMPROOT", "TMPDIR", "TEMP", "TMP")


def ram_root(environ, shm: Path = SHM, need: int = NEED_BYTES) -> Path | None:
    """`shm` if no variable of CHOSEN is set in `environ` and it is a writable folder with
    `need` bytes free, else None."""
    if any(environ.get(name) for name in CHOSEN):
        return None
    if not shm.is_dir() or not os.access(shm, os.W_OK | os.X_OK):
        return None
    stats = os.statvfs(shm)
    return shm if stats.f_bavail * stats.f_frsize >= need else None


def install() -> Path | None:
    """Point pytest's tmp_path root at ram_root's choice (pytest reads PYTEST_DEBUG_TEMPROOT
    when it first makes a base folder); the choice, or None."""
    root = ram_root(os.environ)
    if root is not None:
        os.environ["PYTEST_DEBUG_TEMPROOT"] = str(root)
    return root
