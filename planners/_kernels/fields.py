"""Compiled cost fields: one-source (or many-source) Dijkstra over the whole grid, and the
bookkeeping of a landmark build (the nearest-landmark field, writing table columns).

The graph arrays are those of :mod:`planners._kernels.search` (``cval``, ``nbr``, ``offs``,
``steps``), plus ``plain``: uint8[N], 1 where every one of the cell's 8 moves is allowed and
weighs exactly its step length (all 9 cells of its 3 x 3 block cost 0, or alpha = beta = 0).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .search import STATUS_FOUND, STATUS_HEAP_FULL, edge_weight


@njit(cache=True, nogil=True)
def plain_cells(cval, nbr, W, alpha, beta):  # pragma: no cover - compiled
    """uint8[N]: 1 where all 8 moves of the cell are allowed and each weighs its step.

    A move's weight is step * (1 + alpha / 2 * (cu + cv) + beta * |cu - cv|), which is
    the step itself, bit for bit, when both cost values are 0 (or alpha = beta = 0).
    """
    n = cval.shape[0]
    out = np.zeros(n, np.uint8)
    free_weights = alpha == 0.0 and beta == 0.0
    for u in range(n):
        if nbr[u] != 255:
            continue
        if free_weights:
            out[u] = 1
            continue
        ok = True
        for dr in (-W, 0, W):
            for dc in (-1, 0, 1):
                if cval[u + dr + dc] != 0.0:
                    ok = False
        if ok:
            out[u] = 1
    return out


@njit(cache=True, nogil=True)
def dial_field(
    cval, nbr, plain, offs, steps, alpha, beta, sources, dist, nbuckets, head, ent, nearest
):  # pragma: no cover - compiled
    """Fill dist (float64[N]) with the cost from the nearest source; inf where unreached.

    Dijkstra on a circular queue of buckets of width 1 (Dial's queue with Dinitz's rule):
    every edge weight is >= 1, so the cells of bucket b (keys in [b, b + 1)) only lower
    cells of later buckets, and may be settled in any order. Each cell is then set to
    min over its neighbours u of (dist[u] + w(u, v)) in floating point, the same equation
    any exact Dijkstra solves, so the field is the same to the last bit.

    The queue holds cells, not keys: an entry of cell v in bucket b is stale when dist[v]
    has since dropped below b (it is skipped), and a cell lowered within its bucket is not
    queued twice. ``ent`` (int32[2 * capacity]) holds (cell, next entry) pairs; ``head``
    (int32[nbuckets]) each bucket's first entry; ``nbuckets`` must exceed the largest edge
    weight + 1.

    ``nearest`` (float64[N], or empty to skip) is lowered to dist on every cell settled, and
    the largest finite value it then holds on those cells is found on the way (a
    farthest-point selection's next landmark; the lowest cell on ties).
    Returns (cells settled, status, that cell, its value or -1.0): STATUS_HEAP_FULL when
    ``ent`` is too small.
    (The relaxation is written out twice, for plain cells and for the rest: as a called
    function, even inlined, the kernel ran 10 times slower.)
    """
    ha = 0.5 * alpha
    cap = ent.shape[0] // 2
    for i in range(dist.shape[0]):
        dist[i] = np.inf
    for b in range(nbuckets):
        head[b] = -1
    used = 0
    for i in range(sources.shape[0]):
        s = sources[i]
        if dist[s] == 0.0:
            continue
        if used >= cap:
            return 0, STATUS_HEAP_FULL, 0, -1.0
        dist[s] = 0.0
        ent[2 * used] = s
        ent[2 * used + 1] = head[0]
        head[0] = used
        used += 1
    pending = used
    settled = 0
    track = nearest.shape[0] > 0
    far = 0
    best = -1.0
    b = 0
    while pending > 0:
        slot = b % nbuckets
        e = head[slot]
        head[slot] = -1  # every entry pushed from here on lands in a later bucket
        while e >= 0:
            u = ent[2 * e]
            e = ent[2 * e + 1]
            pending -= 1
            du = dist[u]
            if np.int64(du) != b:
                continue  # stale: u was lowered into an earlier bucket and settled there
            settled += 1
            if track:
                y = nearest[u]
                if du < y:
                    y = du
                    nearest[u] = du
                if y > best or (y == best and u < far):
                    best = y
                    far = u
            if plain[u]:
                for d in range(8):
                    v = u + offs[d]
                    ng = du + steps[d]
                    old = dist[v]
                    if ng < old:
                        dist[v] = ng
                        nb = np.int64(ng)
                        if old != np.inf and np.int64(old) == nb:
                            continue  # its entry in that bucket reads dist[v] when popped
                        if used >= cap:
                            return settled, STATUS_HEAP_FULL, 0, -1.0
                        q = nb % nbuckets
                        ent[2 * used] = v
                        ent[2 * used + 1] = head[q]
                        head[q] = used
                        used += 1
                        pending += 1
                continue
            cu = cval[u]
            m = nbr[u]
            for d in range(8):
                if not (m >> d) & 1:
                    continue
                v = u + offs[d]
                ng = du + edge_weight(steps[d], cu, cval[v], ha, beta)
                old = dist[v]
                if ng < old:
                    dist[v] = ng
                    nb = np.int64(ng)
                    if old != np.inf and np.int64(old) == nb:
                        continue
                    if used >= cap:
                        return settled, STATUS_HEAP_FULL, 0, -1.0
                    q = nb % nbuckets
                    ent[2 * used] = v
                    ent[2 * used + 1] = head[q]
                    head[q] = used
                    used += 1
                    pending += 1
        b += 1
    return settled, STATUS_FOUND, far, best


@njit(cache=True, nogil=True)
def float32_below(x):  # pragma: no cover - compiled
    """The largest float32 <= x (x float64 >= 0 or inf), as float32."""
    f = np.float32(x)
    if np.float64(f) > x:
        f = np.nextafter(f, np.float32(-np.inf))
    return f


@njit(cache=True, nogil=True)
def write_columns(block, count, table, col):  # pragma: no cover - compiled
    """table[:, col + j] = block[j] for j < count, row by row: one contiguous run of
    ``count`` values per table row, where column by column would touch every row once per
    column."""
    for i in range(table.shape[0]):
        row = table[i]
        for j in range(count):
            row[col + j] = block[j, i]


@njit(cache=True, nogil=True)
def write_columns_below(block, count, table, col, scale):  # pragma: no cover - compiled
    """As :func:`write_columns` into a float32 table: scale[j] * block[j] rounded down, so
    each entry is at most scale[j] times the cost it stands for."""
    for i in range(table.shape[0]):
        row = table[i]
        for j in range(count):
            row[col + j] = float32_below(scale[j] * block[j, i])
