"""Growable arrays for the search kernels (numba has no resizable containers of arrays)."""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, nogil=True)
def grow1(a, need):  # pragma: no cover - compiled
    """``a`` if it holds ``need`` items, else a copy at least twice as long."""
    if need <= a.shape[0]:
        return a
    cap = max(need, 2 * a.shape[0])
    b = np.empty(cap, a.dtype)
    b[: a.shape[0]] = a
    return b


@njit(cache=True, nogil=True)
def grow2(a, need):  # pragma: no cover - compiled
    """Row-wise :func:`grow1` of a 2-D array."""
    if need <= a.shape[0]:
        return a
    cap = max(need, 2 * a.shape[0])
    b = np.empty((cap, a.shape[1]), a.dtype)
    b[: a.shape[0]] = a
    return b
