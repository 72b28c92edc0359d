"""Compiled greedy cover for landmark selection (see ``Landmarks.build(strategy="coverage")``)."""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, nogil=True)
def _quality(fa, fb, d):  # pragma: no cover - compiled
    """How much of the pair's cost ``d`` the bound |fa - fb| of one landmark covers, 0..1."""
    x = abs(fa - fb)
    if not x < d:  # also NaN (a side unreachable): no cover
        return 1.0 if x == x and d > 0.0 else 0.0
    return x / d


@njit(cache=True, nogil=True)
def greedy_cover(da, db, dist, forced, count):  # pragma: no cover - compiled
    """Pick ``count`` candidate columns that most raise the pairs' summed bound quality.

    da, db : float64[C, Q]: cost from each pair's first / second end to each candidate.
    dist : float64[Q]: each pair's cost. forced : int64[F]: columns chosen already.
    Returns int64[count] candidate indices (-1 where nothing adds cover).
    """
    n_cand, n_pairs = da.shape
    best = np.zeros(n_pairs)
    for j in forced:
        for q in range(n_pairs):
            a = _quality(da[j, q], db[j, q], dist[q])
            if a > best[q]:
                best[q] = a
    out = np.full(count, -1, np.int64)
    for k in range(count):
        top = 0.0
        pick = -1
        for c in range(n_cand):
            gain = 0.0
            for q in range(n_pairs):
                a = _quality(da[c, q], db[c, q], dist[q])
                if a > best[q]:
                    gain += a - best[q]
            if gain > top:
                top = gain
                pick = c
        if pick < 0:
            break
        out[k] = pick
        for q in range(n_pairs):
            a = _quality(da[pick, q], db[pick, q], dist[q])
            if a > best[q]:
                best[q] = a
    return out
