"""Breadth-first distance tables on the 4-connected graph of free cells."""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["bfs_tables"]  # the fleet's coordinator calls it from its own kernels


@njit(cache=True, nogil=True)
def bfs_tables(nbr, deg, sources, out):  # pragma: no cover - compiled
    """``out[k, v]`` = number of moves between ``sources[k]`` and ``v`` (-1: unreachable).

    The grid graph is undirected, so a table from a goal is every vertex's distance *to*
    that goal.
    """
    n_v = nbr.shape[0]
    queue = np.empty(n_v, np.int32)
    for k in range(sources.shape[0]):
        row = out[k]
        for v in range(n_v):
            row[v] = -1
        s = sources[k]
        row[s] = 0
        head = 0
        tail = 1
        queue[0] = s
        while head < tail:
            u = queue[head]
            head += 1
            du = row[u] + 1
            for j in range(deg[u]):
                w = nbr[u, j]
                if row[w] < 0:
                    row[w] = du
                    queue[tail] = w
                    tail += 1
