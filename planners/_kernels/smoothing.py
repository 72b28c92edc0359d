"""Compiled line-of-sight smoothing (the thesis's Bresenham test)."""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, nogil=True, inline="always")
def box_is_clear(r0, c0, r1, c1, clear):  # pragma: no cover - compiled
    """True when every cell of the box spanned by (r0, c0) and (r1, c1) is passable with
    cost value 0. ``clear`` is the summed-area table of the cells that are not
    (int32[H + 1, W + 1], ``clear[r, c]`` = count in rows < r, cols < c)."""
    ra = min(r0, r1)
    rb = max(r0, r1) + 1
    ca = min(c0, c1)
    cb = max(c0, c1) + 1
    return clear[rb, cb] - clear[ra, cb] - clear[rb, ca] + clear[ra, ca] == 0


@njit(cache=True, nogil=True)
def line_of_sight(r0, c0, r1, c1, W, passable, cval, theta, corner_cutting):  # pragma: no cover
    """True when the Bresenham line (r0, c0) -> (r1, c1) may replace the path between them.

    Every cell on the line is passable, the highest cost value is <= theta and the mean is
    <= theta / 2; without corner cutting a diagonal step also needs both cells beside it
    passable.
    """
    i0 = r0 * W + c0
    i1 = r1 * W + c1
    if not (passable[i0] and passable[i1]) or cval[i0] > theta or cval[i1] > theta:
        return False
    dr = abs(r1 - r0)
    dc = abs(c1 - c0)
    sr = 1 if r1 > r0 else -1
    sc = 1 if c1 > c0 else -1
    err = dc - dr
    r = r0
    c = c0
    total = 0.0
    count = 0
    while True:
        i = r * W + c
        if not passable[i]:
            return False
        v = cval[i]
        if v > theta:
            return False
        total += v
        count += 1
        if r == r1 and c == c1:
            break
        e2 = 2 * err
        nr = r
        nc = c
        if e2 > -dr:
            err -= dr
            nc = c + sc
        if e2 < dc:
            err += dc
            nr = r + sr
        if nr != r and nc != c and not corner_cutting:
            if not passable[nr * W + c] or not passable[r * W + nc]:
                return False
        r = nr
        c = nc
    return total <= 0.5 * theta * count


@njit(cache=True, nogil=True)
def smooth(
    path_rc, W, passable, cval, theta, corner_cutting, clear, use_clear
):  # pragma: no cover - compiled
    """Greedy pass: drop B of A, B, C while the line A-C has line of sight. Returns indices.

    With ``use_clear``, a line whose bounding box holds only passable cost-0 cells (read
    from the summed-area table ``clear``, see :func:`box_is_clear`) has line of sight for
    every theta >= 0 and is accepted without walking it: the same answer, without the
    walk that makes long straight runs quadratic.
    """
    n = path_rc.shape[0]
    keep = np.empty(n, dtype=np.int64)
    if n <= 2:
        for i in range(n):
            keep[i] = i
        return keep[:n]
    keep[0] = 0
    k = 1
    a = 0
    for i in range(1, n - 1):
        if use_clear and box_is_clear(
            path_rc[a, 0], path_rc[a, 1], path_rc[i + 1, 0], path_rc[i + 1, 1], clear
        ):
            continue
        if not line_of_sight(
            path_rc[a, 0],
            path_rc[a, 1],
            path_rc[i + 1, 0],
            path_rc[i + 1, 1],
            W,
            passable,
            cval,
            theta,
            corner_cutting,
        ):
            keep[k] = i
            k += 1
            a = i
    keep[k] = n - 1
    return keep[: k + 1]
