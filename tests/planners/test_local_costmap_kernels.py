"""The local costmap's compiled kernels against plain-Python references written the
obvious way (every half-cell sample of every ray; every offset of the disc), on random
grids and scans: the same cells, the same order, the same state afterwards."""

from __future__ import annotations

import math

import numpy as np
import pytest

from planners._kernels import local_costmap as NK


def _cell(x, y, res, ox, oy, h, w):
    c = math.floor((x - ox) / res)
    r = math.floor((y - oy) / res)
    if r < 0 or r >= h or c < 0 or c >= w:
        return -1
    return r * w + c


def scan_reference(x, y, th, ranges, angles, max_range, res, ox, oy, h, w, occ, known, lidar,
                   seen, free_seen, motion_window, t, hit_stamp, stamp):
    """One scan as NK.scan's docstring says, sample by sample; returns (marks, cleared)."""
    marks, cleared = [], []
    for r, a0 in zip(ranges, angles, strict=True):
        if r < max_range:
            a = a0 + th
            t_hit = r + 0.01 * res
            k = _cell(x + math.cos(a) * t_hit, y + math.sin(a) * t_hit, res, ox, oy, h, w)
            if k >= 0:
                hit_stamp[k] = stamp
                if known[k] == 0:
                    seen[k] = t
                    if occ[k] == 0:
                        occ[k] = 1
                        lidar[k] = NK.TRANSIENT if t - free_seen[k] <= motion_window else NK.STEADY
                        marks.append(k)
    step = 0.5 * res
    for r, a0 in zip(ranges, angles, strict=True):
        a = a0 + th
        dx, dy = math.cos(a), math.sin(a)
        reach = min(r, max_range) - step
        j = 0
        while j * step <= reach:
            s = j * step
            k = _cell(x + dx * s, y + dy * s, res, ox, oy, h, w)
            j += 1
            if k < 0 or hit_stamp[k] == stamp:
                continue
            free_seen[k] = t
            if occ[k] == 0 or known[k] != 0:
                continue
            occ[k] = 0
            lidar[k] = 0
            cleared.append(k)
    return marks, cleared


def band_reference(marked, cleared, occ, base, cover, costs, off_r, off_c, h, w):
    """The inscribed band's update offset by offset; returns the changed (row, col, cost)
    in the order the cells were first reached."""
    touched, seen = [], set()
    for src, sign in ((marked, 1), (cleared, -1)):
        for k in src:
            if base[k] >= NK.LETHAL:
                continue
            r0, c0 = divmod(int(k), w)
            for dr, dc in zip(off_r, off_c, strict=True):
                r, c = r0 + dr, c0 + dc
                if 0 <= r < h and 0 <= c < w:
                    q = r * w + c
                    cover[q] += sign
                    if q not in seen:
                        seen.add(q)
                        touched.append(q)
    out = []
    for q in touched:
        b = base[q]
        v = b
        if occ[q] and b < NK.LETHAL:
            v = NK.LETHAL
        elif cover[q] > 0 and b < NK.INSCRIBED:
            v = NK.INSCRIBED
        if v != costs[q]:
            costs[q] = v
            out.append((q // w, q % w, v))
    return out


@pytest.mark.parametrize("seed", range(12))
def test_scan_matches_sample_by_sample_reference(seed: int) -> None:
    rng = np.random.default_rng(seed)
    h, w = int(rng.integers(5, 60)), int(rng.integers(5, 60))
    res = float(rng.choice([0.05, 0.1, 0.25]))
    ox, oy = rng.uniform(-2, 2, 2)
    n = h * w
    known = (rng.random(n) < 0.05).astype(np.uint8)
    occ = (known | (rng.random(n) < 0.1)).astype(np.uint8)
    lidar = np.where(occ & ~known.astype(bool), NK.STEADY, 0).astype(np.uint8)
    seen = rng.uniform(0, 5, n)
    free_seen = np.where(rng.random(n) < 0.5, rng.uniform(0, 5, n), -np.inf)
    stamps = rng.integers(0, 3, n).astype(np.int64)
    n_rays = int(rng.integers(1, 40))
    max_range = float(rng.uniform(0.5, 6.0))
    ranges = np.where(rng.random(n_rays) < 0.3, max_range, rng.uniform(0, max_range * 1.2,
                                                                        n_rays))
    angles = rng.uniform(-math.pi, math.pi, n_rays)
    # The robot anywhere, inside the grid or outside it (rays that enter it late).
    x = ox + rng.uniform(-0.5, 1.5) * w * res
    y = oy + rng.uniform(-0.5, 1.5) * h * res
    th = float(rng.uniform(-math.pi, math.pi))
    t = 6.0
    ref = [a.copy() for a in (occ, lidar, seen, free_seen, stamps)]
    want_marks, want_cleared = scan_reference(x, y, th, ranges, angles, max_range, res, ox, oy,
                                              h, w, ref[0], known, ref[1], ref[2], ref[3],
                                              2.0, t, ref[4], 7)
    got = [a.copy() for a in (occ, lidar, seen, free_seen, stamps)]
    marks, cleared = np.zeros(n, np.int64), np.zeros(n, np.int64)
    nm, nc = NK.scan(x, y, th, ranges, angles, max_range, res, ox, oy, h, w, got[0], known,
                     got[1], got[2], got[3], 2.0, t, got[4], 7, marks, cleared)
    assert marks[:nm].tolist() == want_marks
    assert cleared[:nc].tolist() == want_cleared
    for a, b in zip(got, ref, strict=True):
        np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("seed", range(12))
def test_band_update_matches_offset_by_offset_reference(seed: int) -> None:
    rng = np.random.default_rng(100 + seed)
    h, w = int(rng.integers(4, 50)), int(rng.integers(4, 50))
    res = 0.1
    radius = float(rng.uniform(0.05, 0.8))
    off_r, off_c = NK.disc_offsets(radius, res)
    rows, half = NK.disc_rows(radius, res)
    n = h * w
    base = np.where(rng.random(n) < 0.1, 254, rng.integers(0, 200, n)).astype(np.uint8)
    occ = (base >= 254).astype(np.uint8)
    cover = np.zeros(n, np.int32)
    costs = base.copy()
    stamps = np.zeros(n, np.int64)
    touched = np.zeros(n, np.int64)
    out_cells, out_costs = np.zeros((n, 2), np.int64), np.zeros(n, np.uint8)
    ref_cover, ref_costs = cover.copy(), costs.copy()
    un_cover, un_costs, un_stamps = cover.copy(), costs.copy(), stamps.copy()
    added = np.zeros(n, bool)
    for stamp in range(1, 6):  # marks, then some cleared again, in turn
        free = np.flatnonzero(~added & (base < 254))
        marked = rng.choice(free, size=min(len(free), int(rng.integers(0, 12))), replace=False)
        on = np.flatnonzero(added)
        cleared = rng.choice(on, size=min(len(on), int(rng.integers(0, 8))), replace=False)
        added[marked] = True
        added[cleared] = False
        occ[marked] = 1
        occ[cleared] = 0
        marked, cleared = marked.astype(np.int64), cleared.astype(np.int64)
        want = band_reference(marked, cleared, occ, base, ref_cover, ref_costs, off_r, off_c,
                              h, w)
        k = NK.band_update(marked, len(marked), cleared, len(cleared), occ, base, cover, costs,
                           rows, half, h, w, stamps, stamp, touched, out_cells, out_costs)
        got = [(int(r), int(c), int(v)) for (r, c), v in zip(out_cells[:k], out_costs[:k],
                                                              strict=True)]
        assert got == want
        np.testing.assert_array_equal(cover, ref_cover)
        np.testing.assert_array_equal(costs, ref_costs)
        # The unordered kernel: the same changes (each once), in any order.
        k = NK.band_update_unordered(marked, len(marked), cleared, len(cleared), occ, base,
                                     un_cover, un_costs, rows, half, h, w, un_stamps, stamp,
                                     touched, out_cells, out_costs)
        got = [(int(r), int(c), int(v)) for (r, c), v in zip(out_cells[:k], out_costs[:k],
                                                              strict=True)]
        assert sorted(got) == sorted(want) and len(set(got)) == len(got)
        np.testing.assert_array_equal(un_cover, ref_cover)
        np.testing.assert_array_equal(un_costs, ref_costs)
    assert (costs[added & (base < 254)] == 254).all()


def test_disc_rows_are_disc_offsets_row_by_row() -> None:
    for radius in (0.0, 0.05, 0.3, 0.5, 0.77):
        off_r, off_c = NK.disc_offsets(radius, 0.1)
        rows, half = NK.disc_rows(radius, 0.1)
        again = [(r, c) for r, hw in zip(rows, half, strict=True) for c in range(-hw, hw + 1)]
        assert again == list(zip(off_r.tolist(), off_c.tolist(), strict=True))
