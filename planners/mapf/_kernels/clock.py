"""A wall clock and a small seeded random generator usable inside compiled kernels."""

from __future__ import annotations

import time

import numpy as np
from numba import njit, objmode


@njit(cache=True)
def now():  # pragma: no cover - compiled
    """``time.perf_counter()`` [s] from compiled code (about 0.5 us a call)."""
    with objmode(t="float64"):
        t = time.perf_counter()
    return t


@njit(cache=True, nogil=True, inline="always")
def rand_u64(state):  # pragma: no cover - compiled
    """xorshift64*: advance ``state[0]`` (uint64, never 0) and return 64 random bits."""
    x = state[0]
    x ^= x >> np.uint64(12)
    x ^= x << np.uint64(25)
    x ^= x >> np.uint64(27)
    state[0] = x
    return x * np.uint64(2685821657736338717)


@njit(cache=True, nogil=True, inline="always")
def rand_float(state):  # pragma: no cover - compiled
    """A uniform float in [0, 1) from :func:`rand_u64`."""
    return (rand_u64(state) >> np.uint64(11)) * (1.0 / 9007199254740992.0)


@njit(cache=True, nogil=True)
def rand_int(state, n):  # pragma: no cover - compiled
    """A uniform int in [0, n)."""
    return np.int64(rand_u64(state) % np.uint64(n))
