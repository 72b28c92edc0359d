"""Slow, obviously-correct reference implementations of the world model's kernels.

Plain Python and numpy over every cell or segment, no shortcuts: the compiled kernels of
``mlb_nav_env._kernels`` are checked against these.
"""

from __future__ import annotations

import math

import numpy as np


def point_square_distance(x, y, x0, y0, size):
    """Distance from (x, y) to the axis-aligned square [x0, x0+size] x [y0, y0+size]."""
    dx = max(x0 - x, 0.0, x - (x0 + size))
    dy = max(y0 - y, 0.0, y - (y0 + size))
    return math.hypot(dx, dy)


def collides(x, y, radius, occ, res, origin=(0.0, 0.0)):
    """Does the disc overlap any occupied cell's square, or reach outside the grid?"""
    ox, oy = origin
    h, w = occ.shape
    if x - radius < ox or y - radius < oy or x + radius > ox + w * res or y + radius > oy + h * res:
        # Outside the grid counts as occupied; touching the boundary exactly is no overlap.
        if min(x - ox, y - oy, ox + w * res - x, oy + h * res - y) < radius:
            return True
    for r, c in zip(*np.nonzero(occ), strict=True):
        if point_square_distance(x, y, ox + c * res, oy + r * res, res) < radius:
            return True
    return False


def _slab(x, y, dx, dy, x0, y0, x1, y1):
    """Entry distance of the ray into the box, or inf (0 when starting inside)."""
    t_lo, t_hi = -math.inf, math.inf
    for p, d, lo, hi in ((x, dx, x0, x1), (y, dy, y0, y1)):
        if d == 0.0:
            if p < lo or p >= hi:
                return math.inf
        else:
            a, b = (lo - p) / d, (hi - p) / d
            t_lo, t_hi = max(t_lo, min(a, b)), min(t_hi, max(a, b))
    if t_hi < max(t_lo, 0.0):
        return math.inf
    return max(t_lo, 0.0)


def cast_ray(x, y, dx, dy, max_range, occ, res, origin=(0.0, 0.0), grow=0.0):
    """Distance to the first occupied square along the ray, or to the grid's edge.

    Squares are closed; ``grow`` [m] enlarges (> 0) or shrinks (< 0) them, to bracket the
    answer where a ray grazes a corner or runs along a cell edge.
    """
    ox, oy = origin
    h, w = occ.shape
    # Leaving the grid rectangle.
    t_exit = math.inf
    for p, d, lo, hi in ((x, dx, ox, ox + w * res), (y, dy, oy, oy + h * res)):
        if d > 0:
            t_exit = min(t_exit, (hi - p) / d)
        elif d < 0:
            t_exit = min(t_exit, (lo - p) / d)
    best = min(max(t_exit, 0.0), max_range)
    for r, c in zip(*np.nonzero(occ), strict=True):
        x0, y0 = ox + c * res, oy + r * res
        best = min(best, _slab(x, y, dx, dy, x0 - grow, y0 - grow, x0 + res + grow,
                               y0 + res + grow))
    return best


def project(px, py, pts):
    """Global nearest point of the polyline: (segment, arc length, signed cross-track)."""
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(pts, axis=0).T))])
    best = (math.inf, 0, 0.0, 0.0)
    for j in range(len(pts) - 1):
        a, b = pts[j], pts[j + 1]
        e = b - a
        l2 = float(e @ e)
        t = 0.0 if l2 == 0 else min(max(float((np.array([px, py]) - a) @ e) / l2, 0.0), 1.0)
        q = a + t * e
        d = math.hypot(px - q[0], py - q[1])
        if d < best[0]:
            cross = e[0] * (py - a[1]) - e[1] * (px - a[0])
            best = (d, j, arc[j] + t * math.sqrt(l2), d if cross >= 0 else -d)
    return best[1], best[2], best[3]


def unicycle(x, y, th, v, w, dt, substeps=20000):
    """Euler integration with many substeps."""
    h = dt / substeps
    for _ in range(substeps):
        x += v * math.cos(th) * h
        y += v * math.sin(th) * h
        th += w * h
    return x, y, th


def lookahead_points(pts, s, spacing, k):
    """The K points of the polyline at arc lengths s + spacing * (1..K), clamped at the end."""
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(pts, axis=0).T))])
    targets = np.minimum(s + spacing * np.arange(1, k + 1), arc[-1])
    return np.stack([np.interp(targets, arc, pts[:, 0]), np.interp(targets, arc, pts[:, 1])], 1)


def to_robot(vectors, th, scale):
    """World vectors -> robot frame / scale, norm-clipped to 1."""
    c, s = math.cos(th), math.sin(th)
    v = np.atleast_2d(vectors)
    out = np.stack([c * v[:, 0] + s * v[:, 1], -s * v[:, 0] + c * v[:, 1]], 1) / scale
    n = np.maximum(np.hypot(out[:, 0], out[:, 1]), 1.0)
    return out / n[:, None]
