"""Compiled edits of a grid graph in place: new cell costs, the moves around them, and the
exact bookkeeping of what kept landmark tables need (the moves or cells that are now
cheaper than in the graph the tables were built on)."""

from __future__ import annotations

import numpy as np
from numba import njit

from .search import edge_weight


@njit(cache=True, nogil=True)
def cell_mask(u, H, W, passable, corner_cutting):  # pragma: no cover - compiled
    """Allowed-move bits of cell u (the rule of planners._graph.move_masks)."""
    if not passable[u]:
        return np.uint8(0)
    r = u // W
    c = u - r * W
    dr = (-1, 1, 0, 0, -1, -1, 1, 1)
    dc = (0, 0, -1, 1, -1, 1, -1, 1)
    m = 0
    for d in range(8):
        nr = r + dr[d]
        nc = c + dc[d]
        if nr < 0 or nr >= H or nc < 0 or nc >= W:
            continue
        if not passable[nr * W + nc]:
            continue
        if d >= 4 and not corner_cutting:
            if not passable[nr * W + c] or not passable[r * W + nc]:
                continue
        m |= 1 << d
    return np.uint8(m)


@njit(cache=True, nogil=True)
def block_cells(cells, H, W):  # pragma: no cover - compiled
    """The cells of the 3 x 3 blocks around ``cells``, each once however many blocks hold
    it (flat, int64), found with a scratch grid over the blocks' bounding box only."""
    n = cells.shape[0]
    if n == 0:
        return np.empty(0, np.int64)
    r0, r1, c0, c1 = H, -1, W, -1
    for i in range(n):
        r = cells[i] // W
        c = cells[i] - r * W
        r0, r1, c0, c1 = min(r0, r), max(r1, r), min(c0, c), max(c1, c)
    r0, c0 = max(r0 - 1, 0), max(c0 - 1, 0)
    r1, c1 = min(r1 + 1, H - 1), min(c1 + 1, W - 1)
    bw = c1 - c0 + 1
    seen = np.zeros((r1 - r0 + 1) * bw, np.bool_)
    out = np.empty(min(9 * n, seen.shape[0]), np.int64)
    k = 0
    for i in range(n):
        r = cells[i] // W
        c = cells[i] - r * W
        for rr in range(max(r - 1, 0), min(r + 2, H)):
            for cc in range(max(c - 1, 0), min(c + 2, W)):
                j = (rr - r0) * bw + (cc - c0)
                if not seen[j]:
                    seen[j] = True
                    out[k] = rr * W + cc
                    k += 1
    return out[:k]


@njit(cache=True, nogil=True)
def set_cells(cells, values, ok, cval, passable, nbr, H, W, corner_cutting):  # pragma: no cover
    """Give ``cells`` their new cost values and passability and redo the moves of the
    3 x 3 block around each (the only cells whose moves depend on them); returns those
    blocks' cells (:func:`block_cells`)."""
    for i in range(cells.shape[0]):
        cval[cells[i]] = values[i]
        passable[cells[i]] = ok[i]
    around = block_cells(cells, H, W)
    for u in around:
        nbr[u] = cell_mask(u, H, W, passable, corner_cutting)
    return around


@njit(cache=True, nogil=True)
def cheaper_bits(u, cval, nbr, cval0, nbr0, offs, steps, ha, beta):  # pragma: no cover
    """Bit d set when move d of cell u is allowed now and either did not exist in the
    tables' graph (``cval0``, ``nbr0``) or is cheaper now than there."""
    m = nbr[u]
    m0 = nbr0[u]
    bits = 0
    for d in range(8):
        if not (m >> d) & 1:
            continue
        v = u + offs[d]
        if not (m0 >> d) & 1:
            bits |= 1 << d
        else:
            w = edge_weight(steps[d], cval[u], cval[v], ha, beta)
            w0 = edge_weight(steps[d], cval0[u], cval0[v], ha, beta)
            if w < w0 * (1.0 - 1e-12):
                bits |= 1 << d
    return np.uint8(bits)


@njit(cache=True, nogil=True)
def popcount8(x):  # pragma: no cover - compiled
    n = 0
    while x:
        n += x & 1
        x >>= 1
    return n


@njit(cache=True, nogil=True)
def edit_tracking_cheaper(
    cells, values, ok, cval, passable, nbr, H, W, corner_cutting,
    cval0, nbr0, bits, offs, steps, alpha, beta,
):  # pragma: no cover - compiled
    """:func:`set_cells`, then redo :func:`cheaper_bits` of the 3 x 3 block around each
    changed cell (every move whose weight or existence can change starts there) into
    ``bits``, once per cell however many blocks hold it. Returns the change of the total
    number of set bits."""
    around = set_cells(cells, values, ok, cval, passable, nbr, H, W, corner_cutting)
    ha = 0.5 * alpha
    delta = 0
    for u in around:
        b = cheaper_bits(u, cval, nbr, cval0, nbr0, offs, steps, ha, beta)
        delta += popcount8(b) - popcount8(bits[u])
        bits[u] = b
    return delta


@njit(cache=True, nogil=True)
def edit_tracking_floor(
    cells, values, ok, cval, passable, nbr, H, W, corner_cutting, cval0, passable0, below
):  # pragma: no cover - compiled
    """:func:`set_cells`, then mark in ``below`` each changed cell that is passable and
    was impassable in the floor map (``cval0``, ``passable0``) or costs less than there.
    Returns the change of the number of marked cells."""
    set_cells(cells, values, ok, cval, passable, nbr, H, W, corner_cutting)
    delta = 0
    for i in range(cells.shape[0]):
        u = cells[i]
        b = passable[u] and (not passable0[u] or cval[u] < cval0[u])
        delta += int(b) - int(below[u])
        below[u] = b
    return delta
