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


@njit(cache=True, nogil=True, inline="always")
def _step(r, c, err, dr, dc, sr, sc):  # pragma: no cover - compiled
    """One step of the Bresenham line: the next cell and decision variable."""
    e2 = 2 * err
    nr = r
    nc = c
    if e2 > -dr:
        err -= dr
        nc = c + sc
    if e2 < dc:
        err += dc
        nr = r + sr
    return nr, nc, err


@njit(cache=True, nogil=True, inline="always")
def _corner_blocked(r, c, nr, nc, W, passable):  # pragma: no cover - compiled
    """True when the step (r, c) -> (nr, nc) is diagonal and a cell beside it is blocked."""
    return nr != r and nc != c and not (passable[nr * W + c] and passable[r * W + nc])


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
        nr, nc, err = _step(r, c, err, dr, dc, sr, sc)
        if not corner_cutting and _corner_blocked(r, c, nr, nc, W, passable):
            return False
        r = nr
        c = nc
    return total <= 0.5 * theta * count


@njit(cache=True, nogil=True)
def chessboard_clearance(zero, H, W):  # pragma: no cover - compiled
    """Per cell, the Chebyshev distance to the nearest cell that is not in ``zero`` (uint8
    flat, 1: passable with cost value 0), capped at 32767 (int16, a fifth of the cache
    int64 would take beside the planner's tables); 0 on those cells. Every cell closer
    than that to a cell is in ``zero``. Two passes of the 3 x 3 unit chamfer, which is
    exact for this metric."""
    big = 32767
    d = np.empty(H * W, np.int16)
    for i in range(H * W):
        d[i] = big if zero[i] else 0
    for r in range(H):
        for c in range(W):
            i = r * W + c
            v = d[i]
            if v == 0:
                continue
            if c > 0 and d[i - 1] + 1 < v:
                v = d[i - 1] + 1
            if r > 0:
                for cc in range(max(c - 1, 0), min(c + 2, W)):
                    if d[i - W + cc - c] + 1 < v:
                        v = d[i - W + cc - c] + 1
            d[i] = v
    for r in range(H - 1, -1, -1):
        for c in range(W - 1, -1, -1):
            i = r * W + c
            v = d[i]
            if v == 0:
                continue
            if c < W - 1 and d[i + 1] + 1 < v:
                v = d[i + 1] + 1
            if r < H - 1:
                for cc in range(max(c - 1, 0), min(c + 2, W)):
                    if d[i + W + cc - c] + 1 < v:
                        v = d[i + W + cc - c] + 1
            d[i] = v
    return d


@njit(cache=True, nogil=True, inline="always")
def _rounded(ad, k, n):  # pragma: no cover - compiled
    """ad * k / n rounded to the nearest integer, halves down: the Bresenham line's offset
    at step k along an axis of extent ad (n the longer extent)."""
    q = (ad * k) // n
    return q + (1 if 2 * (ad * k - q * n) > n else 0)


@njit(cache=True, nogil=True)
def zero_line_of_sight(
    r0, c0, r1, c1, W, passable, zero, corner_cutting, clearance
):  # pragma: no cover - compiled
    """:func:`line_of_sight` for theta = 0, where it asks only that every cell of the line
    be passable with cost value 0, read from ``zero`` (uint8, 1 for those cells).

    The line's cell k (of n + 1) lies at Chebyshev distance k from its start and n - k
    from its end, so the cells within the ``clearance`` (:func:`chessboard_clearance`) of
    either end pass unread, and so do the cells beside their diagonal steps: the walk
    covers only the middle, starting at its cell and decision variable in closed form.
    """
    dr = abs(r1 - r0)
    dc = abs(c1 - c0)
    n = max(dr, dc)
    k = max(clearance[r0 * W + c0] - 1, 0)
    last = min(n - clearance[r1 * W + c1] + 1, n)
    if k > last:
        return True
    sr = 1 if r1 > r0 else -1
    sc = 1 if c1 > c0 else -1
    r = r0 + sr * _rounded(dr, k, n) if k > 0 else r0
    c = c0 + sc * _rounded(dc, k, n) if k > 0 else c0
    err = dc - dr - dr * abs(c - c0) + dc * abs(r - r0)
    while True:
        if not zero[r * W + c]:
            return False
        if k == last:
            return True
        nr, nc, err = _step(r, c, err, dr, dc, sr, sc)
        if not corner_cutting and _corner_blocked(r, c, nr, nc, W, passable):
            return False
        r = nr
        c = nc
        k += 1


@njit(cache=True, nogil=True)
def smooth(
    path_rc, W, passable, cval, theta, corner_cutting, clear, use_clear, zero, clearance
):  # pragma: no cover - compiled
    """Greedy pass: drop B of A, B, C while the line A-C has line of sight. Returns indices.

    With ``use_clear``, a line whose bounding box holds only passable cost-0 cells (read
    from the summed-area table ``clear``, see :func:`box_is_clear`) has line of sight for
    every theta >= 0 and is accepted without walking it: the same answer, without the
    walk that makes long straight runs quadratic. With ``use_clear`` and theta = 0 the
    other lines are walked on ``zero`` and ``clearance`` (:func:`zero_line_of_sight`),
    about 2x faster.
    """
    return _greedy(path_rc, W, passable, cval, theta, corner_cutting, use_clear, clear, zero,
                   clearance, _NO_TILES, False)


TILE_SHIFT = 4  # [cells] log2 of the side of the tiles :func:`smooth_rising` counts in
_NO_TILES = np.zeros((1, 1), np.int32)  # :func:`smooth` reads no tiles


@njit(cache=True, nogil=True, inline="always")
def _tiles_empty(r0, c0, r1, c1, tiles):  # pragma: no cover - compiled
    """True when no tile the box spanned by (r0, c0), (r1, c1) touches counts a cell."""
    for tr in range(min(r0, r1) >> TILE_SHIFT, (max(r0, r1) >> TILE_SHIFT) + 1):
        for tc in range(min(c0, c1) >> TILE_SHIFT, (max(c0, c1) >> TILE_SHIFT) + 1):
            if tiles[tr, tc] != 0:
                return False
    return True


@njit(cache=True, nogil=True)
def _greedy(
    path_rc, W, passable, cval, theta, corner_cutting, use_clear, clear, zero, clearance,
    tiles, rising
):  # pragma: no cover - compiled
    """The pass of :func:`smooth` and :func:`smooth_rising`: a line is judged on the
    tables (``clear``, then ``zero`` and ``clearance`` at theta = 0) with ``use_clear``,
    and with ``rising`` only where its box touches no counted tile; else it is walked on
    ``passable`` and ``cval``."""
    n = path_rc.shape[0]
    keep = np.empty(n, dtype=np.int64)
    if n <= 2:
        for i in range(n):
            keep[i] = i
        return keep[:n]
    on_zero = theta == 0.0
    keep[0] = 0
    k = 1
    a = 0
    for i in range(1, n - 1):
        r0, c0, r1, c1 = path_rc[a, 0], path_rc[a, 1], path_rc[i + 1, 0], path_rc[i + 1, 1]
        if use_clear and (not rising or _tiles_empty(r0, c0, r1, c1, tiles)):
            if box_is_clear(r0, c0, r1, c1, clear):
                continue
            if on_zero:
                seen = zero_line_of_sight(r0, c0, r1, c1, W, passable, zero, corner_cutting,
                                          clearance)
            else:
                seen = line_of_sight(r0, c0, r1, c1, W, passable, cval, theta, corner_cutting)
        else:
            seen = line_of_sight(r0, c0, r1, c1, W, passable, cval, theta, corner_cutting)
        if not seen:
            keep[k] = i
            k += 1
            a = i
    keep[k] = n - 1
    return keep[: k + 1]


@njit(cache=True, nogil=True)
def smooth_rising(
    path_rc, W, passable, cval, theta, corner_cutting, clear, zero, clearance, tiles
):  # pragma: no cover - compiled
    """:func:`smooth` on a map that is a base map with some of its passable cells made
    impassable (and no other change): ``clear``, ``zero`` and ``clearance`` are the base
    map's tables (``smooth``'s), ``tiles`` counts the cells made impassable per tile of
    2**TILE_SHIFT cells. A line whose bounding box touches no counted tile has the same
    cells as on the base map (the cells beside its diagonal steps lie in the box too), so
    it is judged on the base's tables; the others are walked on the map as it is
    (``passable``, ``cval``). The same indices as ``smooth`` on the map as it is."""
    return _greedy(path_rc, W, passable, cval, theta, corner_cutting, True, clear, zero,
                   clearance, tiles, True)


@njit(cache=True, nogil=True)
def count_made_impassable(flat, ok, base_passable, marks, tiles, W):  # pragma: no cover
    """Cells ``flat`` are passable now where ``ok``: keep ``marks`` (1: passable on the
    base map, impassable now) and their count per tile (``tiles``) up to date."""
    for i in range(flat.shape[0]):
        c = flat[i]
        m = (not ok[i]) and base_passable[c]
        if m != marks[c]:
            r = c // W
            tiles[r >> TILE_SHIFT, (c - r * W) >> TILE_SHIFT] += 1 if m else -1
            marks[c] = m
