"""Compiled kernels of the robot's local costmap (private; numba only).

:class:`mlb_nav_env.navigation.LocalCostmap` keeps its grids as flat arrays and hands
them here: a lidar scan's marking and clearing (with the time each mark was last seen),
the expiry of marks not seen again, the agents' tracked footprints, and the costs of
the cells around every change under the inscribed band (an added obstacle makes the
cells within the inscribed radius impassable, nothing else). Cells are flat indices
``row * W + col``; every output buffer is filled from 0 and its count returned.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

LETHAL = 254
INSCRIBED = 253
STEADY = 1  # a lidar mark on a cell not seen free shortly before: an obstacle that was there
TRANSIENT = 2  # a lidar mark on a cell seen free shortly before: something moved in


@njit(cache=True, nogil=True)
def _cell(x, y, res, ox, oy, h, w):  # pragma: no cover - compiled
    """Flat index of the cell holding (x, y) [m], or -1 outside the grid."""
    c = math.floor((x - ox) / res)
    r = math.floor((y - oy) / res)
    if r < 0 or r >= h or c < 0 or c >= w:
        return -1
    return int(r) * w + int(c)


@njit(cache=True, nogil=True)
def _count_samples(reach, step):  # pragma: no cover - compiled
    """How many j >= 0 have j * step <= reach (as computed in floating point)."""
    if not reach >= 0.0:
        return 0
    m = int(reach / step) + 1
    while m > 0 and (m - 1) * step > reach:
        m -= 1
    while m * step <= reach:
        m += 1
    return m


@njit(cache=True, nogil=True)
def scan(x, y, th, ranges, angles, max_range, res, ox, oy, h, w, occ, known, lidar, seen,
         free_seen, motion_window, t, hit_stamp, stamp, marks,
         cleared):  # pragma: no cover - compiled
    """Fold one scan in. Hits (a hundredth of a cell past each measured range below
    ``max_range``) are marked and stamped ``seen = t``; the points every half cell along
    each ray, short of its end by half a cell, clear the lidar marks they pass (never a
    ``known`` cell, never a cell hit by this scan) and stamp ``free_seen = t``. A new
    mark on a cell seen free within ``motion_window`` [s] is something that moved in
    (``lidar`` 2, TRANSIENT), else an obstacle that was there (``lidar`` 1, STEADY).
    Returns (n_marked, n_cleared) of ``marks`` and ``cleared``."""
    nm = 0
    nc = 0
    n = ranges.shape[0]
    for i in range(n):
        r = ranges[i]
        if r < max_range:
            a = angles[i] + th
            t_hit = r + 0.01 * res
            k = _cell(x + math.cos(a) * t_hit, y + math.sin(a) * t_hit, res, ox, oy, h, w)
            if k >= 0:
                hit_stamp[k] = stamp
                if known[k] == 0:
                    seen[k] = t
                    if occ[k] == 0:
                        occ[k] = 1
                        lidar[k] = TRANSIENT if t - free_seen[k] <= motion_window else STEADY
                        marks[nm] = k
                        nm += 1
    step = 0.5 * res
    most = _count_samples(max_range, step)
    gr = np.empty(most)
    gc = np.empty(most)
    for i in range(n):
        a = angles[i] + th
        dx = math.cos(a)
        dy = math.sin(a)
        reach = min(ranges[i], max_range) - step
        m = _count_samples(reach, step)
        # The sample points in cell units first (a loop the compiler vectorises), ...
        for j in range(m):
            s = j * step
            gc[j] = (x + dx * s - ox) / res
            gr[j] = (y + dy * s - oy) / res
        # ... then their cells' effects, in order (u in the grid iff 0 <= u < its size,
        # and then int(u) is floor(u), as in _cell); a point in the cell of the one
        # before it changes nothing more.
        last = -1
        for j in range(m):
            r = gr[j]
            c = gc[j]
            if not (r >= 0.0 and r < h and c >= 0.0 and c < w):
                last = -1
                continue
            k = int(r) * w + int(c)
            if k == last:
                continue
            last = k
            if hit_stamp[k] == stamp:
                continue
            free_seen[k] = t
            if occ[k] == 0 or known[k] != 0:
                continue
            occ[k] = 0
            lidar[k] = 0
            cleared[nc] = k
            nc += 1
    return nm, nc


@njit(cache=True, nogil=True)
def expire(occ, lidar, seen, marks_list, n_list, t, persistence, steady_persistence, x, y,
           keep_radius, res, ox, oy, w, cleared, n_cleared):  # pragma: no cover - compiled
    """Clear every lidar mark of ``marks_list[:n_list]`` last seen more than
    ``persistence`` [s] (a TRANSIENT one) or ``steady_persistence`` (a STEADY one) before
    ``t`` (any, with ``persistence`` < 0: a recovery), unless
    its centre lies within ``keep_radius`` [m] of (x, y); drop the entries of cells no
    longer marked. Appends to ``cleared`` from ``n_cleared``; returns (the list's new
    length, the new count of ``cleared``)."""
    keep = 0
    nc = n_cleared
    r2 = keep_radius * keep_radius
    for i in range(n_list):
        k = marks_list[i]
        if lidar[k] == 0:
            continue
        keep_for = persistence if lidar[k] == TRANSIENT else steady_persistence
        if persistence < 0.0 or t - seen[k] > keep_for:
            cx = ox + (k % w + 0.5) * res - x
            cy = oy + (k // w + 0.5) * res - y
            if cx * cx + cy * cy > r2:
                occ[k] = 0
                lidar[k] = 0
                cleared[nc] = k
                nc += 1
                continue
        marks_list[keep] = k
        keep += 1
    return keep, nc


@njit(cache=True, nogil=True)
def track(new, w, occ, known, tracked, old, n_old, stamp_grid, stamp, marks,
          cleared):  # pragma: no cover - compiled
    """Make the cells ``new`` ((N, 2) row, col of a W-wide grid; duplicates allowed) the
    tracked obstacles: mark those not occupied, clear the earlier ones ``old[:n_old]``
    (flat) left out (unless known). Rewrites ``old`` with the new set; returns (its
    length, n_marked, n_cleared)."""
    nm = 0
    nn = 0
    for i in range(new.shape[0]):
        k = new[i, 0] * w + new[i, 1]
        if stamp_grid[k] == stamp:
            continue
        stamp_grid[k] = stamp
        if occ[k] == 0:
            occ[k] = 1
            marks[nm] = k
            nm += 1
        tracked[k] = 1
    nc = 0
    for i in range(n_old):
        k = old[i]
        if stamp_grid[k] != stamp:
            tracked[k] = 0
            if occ[k] != 0 and known[k] == 0:
                occ[k] = 0
                cleared[nc] = k
                nc += 1
    for i in range(new.shape[0]):  # the new set, once each
        k = new[i, 0] * w + new[i, 1]
        if tracked[k] == 1:
            tracked[k] = 2
            old[nn] = k
            nn += 1
    for i in range(nn):
        tracked[old[i]] = 1
    return nn, nm, nc


@njit(cache=True, nogil=True)
def _settle(touched, n_touched, occ, base, cover, costs, w, out_cells,
            out_costs):  # pragma: no cover - compiled
    """The cost now of each cell of ``touched[:n_touched]``: max(base, 254 on an added
    obstacle, 253 where covered, else 0); the cells whose cost changed, in that order,
    to ``out_cells`` ((n, 2) row, col) and ``out_costs``. Returns n."""
    n = 0
    for i in range(n_touched):
        q = touched[i]
        b = base[q]
        v = b
        if occ[q] != 0 and b < LETHAL:
            v = LETHAL
        elif cover[q] > 0 and b < INSCRIBED:
            v = INSCRIBED
        if v != costs[q]:
            costs[q] = v
            out_cells[n, 0] = q // w
            out_cells[n, 1] = q % w
            out_costs[n] = v
            n += 1
    return n


@njit(cache=True, nogil=True)
def band_update(marked, n_marked, cleared, n_cleared, occ, base, cover, costs, rows, half,
                h, w, touched_stamp, stamp, touched, out_cells, out_costs):  # pragma: no cover
    """Update the inscribed band over ``base`` after ``marked`` cells became obstacles and
    ``cleared`` ones free: ``cover`` counts the added obstacles within the inscribed
    radius of each cell (the disc of :func:`disc_rows`: row offsets ``rows``, each
    spanning columns -``half`` to ``half``); a cell's cost is max(base, 254 on an added
    obstacle, 253 where covered, else 0). Writes the cells whose cost changed to
    ``out_cells`` ((n, 2) row, col) and ``out_costs`` in the order they were first
    reached (marked cells, then cleared ones, each's disc row by row, left to right);
    ``touched`` is scratch. Returns n."""
    n_out = 0
    for pass_ in range(2):
        src = marked if pass_ == 0 else cleared
        count = n_marked if pass_ == 0 else n_cleared
        sign = 1 if pass_ == 0 else -1
        for i in range(count):
            k = src[i]
            if base[k] >= LETHAL:
                continue  # a base obstacle is not an added one
            r0 = k // w
            c0 = k % w
            for j in range(rows.shape[0]):
                r = r0 + rows[j]
                if r < 0 or r >= h:
                    continue
                lo = max(c0 - half[j], 0)
                hi = min(c0 + half[j], w - 1)
                q0 = r * w
                for q in range(q0 + lo, q0 + hi + 1):
                    cover[q] += sign
                    if touched_stamp[q] != stamp:
                        touched_stamp[q] = stamp
                        touched[n_out] = q
                        n_out += 1
    return _settle(touched, n_out, occ, base, cover, costs, w, out_cells, out_costs)


@njit(cache=True, nogil=True)
def band_update_unordered(marked, n_marked, cleared, n_cleared, occ, base, cover, costs, rows,
                          half, h, w, touched_stamp, stamp, touched, out_cells,
                          out_costs):  # pragma: no cover - compiled
    """:func:`band_update`'s cells and costs, in another order (for a caller that has no
    use for the order): only the cells whose cover crossed zero, or whose occupancy
    changed, are looked at again (a cell's cost can change only so), so the stamps are
    touched for those only. Returns n."""
    n_cand = 0
    for pass_ in range(2):
        src = marked if pass_ == 0 else cleared
        count = n_marked if pass_ == 0 else n_cleared
        sign = 1 if pass_ == 0 else -1
        crossed = 1 if pass_ == 0 else 0  # the cover after crossing zero
        for i in range(count):
            k = src[i]
            if base[k] >= LETHAL:
                continue  # a base obstacle is not an added one
            if touched_stamp[k] != stamp:  # its occupancy changed
                touched_stamp[k] = stamp
                touched[n_cand] = k
                n_cand += 1
            r0 = k // w
            c0 = k % w
            for j in range(rows.shape[0]):
                r = r0 + rows[j]
                if r < 0 or r >= h:
                    continue
                lo = max(c0 - half[j], 0)
                hi = min(c0 + half[j], w - 1)
                q0 = r * w
                for q in range(q0 + lo, q0 + hi + 1):
                    c = cover[q] + sign
                    cover[q] = c
                    if c == crossed and touched_stamp[q] != stamp:
                        touched_stamp[q] = stamp
                        touched[n_cand] = q
                        n_cand += 1
    return _settle(touched, n_cand, occ, base, cover, costs, w, out_cells, out_costs)


@njit(cache=True, nogil=True)
def track_band(new, n_new, h, w, occ, known, tracked, old, n_old, stamps, stamp, marked,
               cleared, base, cover, costs, rows, half, touched, out_cells, out_costs, dirty,
               dirty_list, n_dirty, ordered):  # pragma: no cover - compiled
    """:func:`track` of ``new[:n_new]`` (with ``stamp``), then :func:`band_update` (with
    ``stamp + 1``; :func:`band_update_unordered` unless ``ordered``) and
    :func:`note_dirty` of its output, in one call. Returns (the tracked set's length,
    n_marked, n_cleared, n_out, n_dirty)."""
    nn, nm, nc = track(new[:n_new], w, occ, known, tracked, old, n_old, stamps, stamp,
                       marked, cleared)
    n_out = 0
    if (nm > 0 or nc > 0) and ordered:
        n_out = band_update(marked, nm, cleared, nc, occ, base, cover, costs, rows, half, h,
                            w, stamps, stamp + 1, touched, out_cells, out_costs)
    elif nm > 0 or nc > 0:
        n_out = band_update_unordered(marked, nm, cleared, nc, occ, base, cover, costs, rows,
                                      half, h, w, stamps, stamp + 1, touched, out_cells,
                                      out_costs)
    if n_out:
        n_dirty = note_dirty(out_cells, n_out, w, dirty, dirty_list, n_dirty)
    return nn, nm, nc, n_out, n_dirty


@njit(cache=True, nogil=True)
def note_dirty(cells, n, w, dirty, dirty_list, n_dirty):  # pragma: no cover - compiled
    """Add the cells ``cells[:n]`` ((row, col)) not yet in ``dirty_list[:n_dirty]`` to it
    (``dirty`` flags the members); returns its new length."""
    for i in range(n):
        k = cells[i, 0] * w + cells[i, 1]
        if dirty[k] == 0:
            dirty[k] = 1
            dirty_list[n_dirty] = k
            n_dirty += 1
    return n_dirty


@njit(cache=True, nogil=True)
def sense(x, y, th, ranges, angles, max_range, t, res, ox, oy, h, w, occ, known, lidar,
          seen, free_seen, motion_window, stamps, stamp, marked, cleared, marks_list,
          n_marks, persistence, steady_persistence, base, cover, costs, rows, half,
          touched, out_cells, out_costs, dirty, dirty_list, n_dirty):  # pragma: no cover - compiled
    """One scan under the inscribed band in one call: :func:`scan` (with ``stamp``), the
    new marks appended to ``marks_list``, :func:`expire` (``persistence`` < 0: none),
    :func:`band_update` (with ``stamp + 1``) and :func:`note_dirty` of its output.
    Returns (n_marked, n_cleared, n_out, n_marks, n_dirty)."""
    nm, nc = scan(x, y, th, ranges, angles, max_range, res, ox, oy, h, w, occ, known, lidar,
                  seen, free_seen, motion_window, t, stamps, stamp, marked, cleared)
    for i in range(nm):
        marks_list[n_marks + i] = marked[i]
    n_marks += nm
    if persistence >= 0.0:
        n_marks, nc = expire(occ, lidar, seen, marks_list, n_marks, t, persistence,
                             steady_persistence, 0.0, 0.0, -1.0, res, ox, oy, w, cleared, nc)
    n_out = 0
    if nm > 0 or nc > 0:
        n_out = band_update(marked, nm, cleared, nc, occ, base, cover, costs, rows, half,
                            h, w, stamps, stamp + 1, touched, out_cells, out_costs)
        n_dirty = note_dirty(out_cells, n_out, w, dirty, dirty_list, n_dirty)
    return nm, nc, n_out, n_marks, n_dirty


def disc_offsets(radius: float, resolution: float) -> tuple[np.ndarray, np.ndarray]:
    """Row and column offsets of the cells whose centres lie within ``radius`` [m] of a
    cell's centre (as :func:`planners.costmap.inflate` measures: sqrt of the squared
    distance in cells, times the resolution)."""
    k = math.ceil(radius / resolution) + 1
    rr, cc = np.mgrid[-k : k + 1, -k : k + 1]
    d = np.sqrt((rr * rr + cc * cc).astype(np.float64)) * resolution
    inside = d <= radius
    return (np.ascontiguousarray(rr[inside].astype(np.int64)),
            np.ascontiguousarray(cc[inside].astype(np.int64)))


def disc_rows(radius: float, resolution: float) -> tuple[np.ndarray, np.ndarray]:
    """The disc of :func:`disc_offsets` row by row: the row offsets (ascending) and, for
    each, the half-width of its columns (a disc's row is one run: row ``rows[j]`` holds
    the columns ``-half[j] .. half[j]``, in :func:`disc_offsets`'s order)."""
    off_r, off_c = disc_offsets(radius, resolution)
    rows = np.unique(off_r)
    half = np.array([off_c[off_r == r].max() for r in rows], dtype=np.int64)
    return np.ascontiguousarray(rows.astype(np.int64)), np.ascontiguousarray(half)
