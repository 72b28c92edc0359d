"""Compiled edits of a grid graph in place: new cell costs, the moves around them, and
whether any edge got cheaper (which would break kept landmark tables)."""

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
def set_cells(cells, values, ok, cval, passable, nbr, H, W, corner_cutting):  # pragma: no cover
    """Give ``cells`` their new cost values and passability and redo the moves of the
    3 x 3 block around each (the only cells whose moves depend on them)."""
    for i in range(cells.shape[0]):
        cval[cells[i]] = values[i]
        passable[cells[i]] = ok[i]
    for i in range(cells.shape[0]):
        r = cells[i] // W
        c = cells[i] - r * W
        for rr in range(max(r - 1, 0), min(r + 2, H)):
            for cc in range(max(c - 1, 0), min(c + 2, W)):
                nbr[rr * W + cc] = cell_mask(rr * W + cc, H, W, passable, corner_cutting)


@njit(cache=True, nogil=True)
def edit_and_count_cheaper(
    cells, values, ok, cval, passable, nbr, offs, steps, H, W, alpha, beta, corner_cutting
):  # pragma: no cover - compiled
    """:func:`set_cells`, returning how many moves became cheaper or newly allowed.

    Every move whose weight can change starts in the 3 x 3 block around a changed cell.
    """
    ha = 0.5 * alpha
    n = cells.shape[0]
    aff = np.empty(9 * n, dtype=np.int64)
    old = np.full((9 * n, 8), np.inf)
    k = 0
    for i in range(n):
        r = cells[i] // W
        c = cells[i] - r * W
        for rr in range(max(r - 1, 0), min(r + 2, H)):
            for cc in range(max(c - 1, 0), min(c + 2, W)):
                u = rr * W + cc
                aff[k] = u
                m = nbr[u]
                for d in range(8):
                    if (m >> d) & 1:
                        old[k, d] = edge_weight(steps[d], cval[u], cval[u + offs[d]], ha, beta)
                k += 1
    set_cells(cells, values, ok, cval, passable, nbr, H, W, corner_cutting)
    cheaper = 0
    for j in range(k):
        u = aff[j]
        m = nbr[u]
        for d in range(8):
            if (m >> d) & 1:
                w = edge_weight(steps[d], cval[u], cval[u + offs[d]], ha, beta)
                if w < old[j, d] * (1.0 - 1e-12):
                    cheaper += 1
    return cheaper
