"""Compiled path extraction: a found path's (row, col) cells, cost, length and highest cell
cost in one call.

Graph arrays as in :mod:`.search`; ``costs`` is the costmap's flat uint8 costs.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .search import edge_weight, join, trace


@njit(cache=True, nogil=True)
def extract(flat, cval, costs, W, alpha, beta):  # pragma: no cover - compiled
    """What a result needs of the path ``flat`` (flat cells, start first).

    Returns (rc int64[N, 2], cost, straight moves, diagonal moves, highest cell cost).
    """
    n = flat.shape[0]
    rc = np.empty((n, 2), dtype=np.int64)
    ha = 0.5 * alpha
    cost = 0.0
    straight = 0
    diagonal = 0
    top = 0
    for i in range(n):
        v = flat[i]
        r = v // W
        rc[i, 0] = r
        rc[i, 1] = v - r * W
        if costs[v] > top:
            top = costs[v]
        if i > 0:
            u = flat[i - 1]
            if abs(rc[i, 0] - rc[i - 1, 0]) + abs(rc[i, 1] - rc[i - 1, 1]) == 2:
                diagonal += 1
                cost += edge_weight(np.sqrt(2.0), cval[u], cval[v], ha, beta)
            else:
                straight += 1
                cost += edge_weight(1.0, cval[u], cval[v], ha, beta)
    return rc, cost, straight, diagonal, top


@njit(cache=True, nogil=True)
def extract_chain(par_f, par_r, end, two_sided, cval, costs, W, alpha, beta):  # pragma: no cover
    """:func:`extract` of the path a search left in its parent arrays, in one call: the
    chain from the root of ``par_f`` to ``end``, and with ``two_sided`` on through
    ``par_r`` to its root (``end`` is then where the two searches met)."""
    flat = join(par_f, par_r, end) if two_sided else trace(par_f, end)
    return extract(flat, cval, costs, W, alpha, beta)
