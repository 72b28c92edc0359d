"""Slow, obviously correct references the warehouse code is checked against.

- ``rasterize_by_centres``: a cell is occupied when its centre lies in a shelf.
- ``map_server_values``: Nav2's map_io pixel loop, transcribed one pixel at a time.
- ``rect_gap``: the distance between two axis-aligned rectangles.
"""

from __future__ import annotations

import math

import numpy as np

from warehouses import Layout, Shelf


def rasterize_by_centres(layout: Layout, res: float) -> tuple[np.ndarray, np.ndarray]:
    """(occupancy, ambiguous): centre-in-shelf occupancy and the cells whose centre lies
    within 1e-6 m of a shelf edge (where rounding may go either way)."""
    rows, cols = round(layout.height / res), round(layout.width / res)
    xc = (np.arange(cols) + 0.5) * res
    yc = (np.arange(rows) + 0.5) * res
    occ = np.zeros((rows, cols), bool)
    amb = np.zeros((rows, cols), bool)
    eps = 1e-6
    for s in layout.shelves:
        for r in range(rows):
            y = yc[r]
            if not (s.y - eps <= y <= s.y1 + eps):
                continue
            for c in range(cols):
                x = xc[c]
                if s.x <= x < s.x1 and s.y <= y < s.y1:
                    occ[r, c] = True
                if (s.x - eps <= x <= s.x1 + eps) and (
                    min(abs(x - s.x), abs(x - s.x1)) < eps or min(abs(y - s.y), abs(y - s.y1)) < eps
                ):
                    amb[r, c] = True
    occ[0, :] = occ[-1, :] = occ[:, 0] = occ[:, -1] = True
    return occ, amb


def rect_gap(a: Shelf, b: Shelf) -> float:
    """Euclidean distance between two closed rectangles (0 when they touch or overlap)."""
    dx = max(b.x - a.x1, a.x - b.x1, 0.0)
    dy = max(b.y - a.y1, a.y - b.y1, 0.0)
    return math.hypot(dx, dy)


def rect_overlap(a: Shelf, b: Shelf) -> float:
    """Area [m^2] of the intersection of two rectangles."""
    dx = min(a.x1, b.x1) - max(a.x, b.x)
    dy = min(a.y1, b.y1) - max(a.y, b.y)
    return max(dx, 0.0) * max(dy, 0.0)


def map_server_values(
    pixels: np.ndarray,
    *,
    mode: str,
    negate: bool,
    occupied_thresh: float,
    free_thresh: float,
    maxval: float = 255.0,
) -> np.ndarray:
    """OccupancyGrid data (int, -1 unknown) from pixels, rows already flipped (row 0 bottom).

    ``pixels`` is (H, W) grey, (H, W, 2) grey + alpha, (H, W, 3) RGB or (H, W, 4) RGBA, in
    0..maxval. A transcription of ``loadMapFromFile`` in nav2_map_server/src/map_io.cpp.
    """
    px = np.asarray(pixels, dtype=np.float64)
    if px.ndim == 2:
        px = px[..., None]
    h, w, nch = px.shape
    out = np.zeros((h, w), dtype=np.int64)
    has_alpha = nch in (2, 4)
    for y in range(h):
        for x in range(w):
            p = px[y, x]
            if nch in (1, 2):
                rgb = [p[0], p[0], p[0]]
            else:
                rgb = [p[0], p[1], p[2]]
            alpha = p[-1] if has_alpha else maxval
            channels = list(rgb)
            if mode == "trinary" and has_alpha:
                channels.append(alpha)
            shade = (sum(channels) / len(channels)) / maxval
            occ = shade if negate else 1.0 - shade
            if mode == "trinary":
                if occupied_thresh < occ:
                    v = 100
                elif occ < free_thresh:
                    v = 0
                else:
                    v = -1
            elif mode == "scale":
                if alpha != maxval:
                    v = -1
                elif occupied_thresh < occ:
                    v = 100
                elif occ < free_thresh:
                    v = 0
                else:
                    v = int(np.rint((occ - free_thresh) / (occupied_thresh - free_thresh) * 100.0))
            else:  # raw
                q = math.floor(shade * 255 + 0.5)
                v = q if 0 <= q <= 100 else -1
            out[h - y - 1, x] = v
    return out
