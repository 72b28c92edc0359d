"""Compiled bounded distance transform for inflating costmaps."""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, nogil=True)
def bounded_sq_distance(occ, r2_max, far):  # pragma: no cover - compiled
    """Squared distance [cells^2] from every cell centre to the nearest occupied cell centre:
    exact where it is <= ``r2_max``, ``far`` elsewhere, 0 on occupied cells.

    Only occupied cells with a free 4-neighbour stamp their disc: the nearest obstacle of a
    free cell always has one (otherwise its neighbour towards the free cell is nearer).
    """
    h, w = occ.shape
    out = np.full((h, w), far, dtype=np.int64)
    rad = 0
    while (rad + 1) * (rad + 1) <= r2_max:
        rad += 1
    for r in range(h):
        for c in range(w):
            if not occ[r, c]:
                continue
            out[r, c] = 0
            edge = (
                (r > 0 and not occ[r - 1, c])
                or (r < h - 1 and not occ[r + 1, c])
                or (c > 0 and not occ[r, c - 1])
                or (c < w - 1 and not occ[r, c + 1])
            )
            if not edge:
                continue
            for dr in range(-rad, rad + 1):
                rr = r + dr
                if rr < 0 or rr >= h:
                    continue
                for dc in range(-rad, rad + 1):
                    d2 = dr * dr + dc * dc
                    cc = c + dc
                    if d2 > r2_max or cc < 0 or cc >= w:
                        continue
                    if d2 < out[rr, cc]:
                        out[rr, cc] = d2
    return out
