"""Compiled helpers for landmark tables."""

from __future__ import annotations

from numba import njit


@njit(cache=True, nogil=True)
def interleave(src, out):  # pragma: no cover - compiled
    """out[i, k] = src[k, i]: L contiguous fields into one cell-major (N, L) table.

    Reads L sequential streams and writes rows in order, so each cache line of the table
    is written once (a column-by-column numpy copy rewrites every line L times).
    """
    n = src.shape[1]
    m = src.shape[0]
    for i in range(n):
        for k in range(m):
            out[i, k] = src[k, i]
