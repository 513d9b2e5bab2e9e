"""numba, when the `fast` extra is installed, and how the kernels are compiled."""

from __future__ import annotations

try:
    import numba
except ImportError:  # the `fast` extra is not installed: the numpy reference runs
    numba = None

#: the bootstrap targets (`shepherd.agents.ids.TARGETS`) as the kernels take them
TARGET_CODES = {"max": 0, "mean": 1, "combined": 2}


def jit(function):
    """Compiled once and cached on disk next to this module (or in numba's user cache);
    where neither is writable, numba refuses to cache, and each process compiles anew."""
    if numba is None:
        return function
    try:
        return numba.njit(cache=True, nogil=True, error_model="numpy")(function)
    except RuntimeError:  # "cannot cache function ...: no locator available"
        return numba.njit(nogil=True, error_model="numpy")(function)
