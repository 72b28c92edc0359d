"""Random warehouses: seeded variations on the thesis warehouse, connected by construction.

What varies: the floor size (parameters), the depth of the dock apron, the number of rack
rows and whether each is single or back to back, the aisle widths (default 1.2 m to 3 m),
0 to 2 cross aisles and so the length of the rack rows, missing racks and gaps through
rows, a small-parts area of small shelves on the east side, the docks, staging object
areas, pick stations and chargers.

Why every layout is connected: the rack area is ringed by aisles at least
``aisle_range[0]`` wide (west, east, front, top); every aisle between rows runs from the
west aisle to the east aisle; every other obstacle stands against a wall or another
shelf, or has at least that much space around it. Taking racks away only widens aisles.
On a grid of ``res`` m/cell, an aisle keeps free (cost 0) cells when it is at least
``(2 R + 2) res`` wide, with ``R = max(inflation radius [cells], inscribed radius / res)``:
the default 1.2 m suffices up to 0.1 m/cell with a 5-cell band, and at 0.05 m/cell for
inscribed radii up to 0.5 m. The tests check 1000 seeds.
"""

from __future__ import annotations

import itertools

import numpy as np

from ..layout import Layout, PlaceKind, Shelf, ShelfKind, _finite
from ._parts import (
    CHARGER_Y,
    DOCK_Y,
    OBJECT_H,
    OBJECT_W,
    RACK_DEPTH,
    SMALL_DEPTH,
    SMALL_LENGTH,
    object_area,
    places,
    rack_row,
)

MIN_WIDTH, MIN_HEIGHT = 20.0, 15.0  # [m]
MAX_SIDE = 500.0  # [m]
MIN_BLOCK = 4.0  # [m] shortest rack row between cross aisles
MIN_AISLE = 1.0  # [m] narrowest allowed aisle_range[0]


def _check(width: object, height: object, aisle_range: object) -> tuple[float, float, float, float]:
    w, h = _finite("width", width), _finite("height", height)
    if not (MIN_WIDTH <= w <= MAX_SIDE and MIN_HEIGHT <= h <= MAX_SIDE):
        raise ValueError(
            f"random layouts need {MIN_WIDTH} <= width <= {MAX_SIDE} and "
            f"{MIN_HEIGHT} <= height <= {MAX_SIDE} [m], got width={w}, height={h}"
        )
    try:
        lo, hi = (_finite("aisle_range", v) for v in aisle_range)  # type: ignore[attr-defined]
    except TypeError:
        raise ValueError(f"aisle_range must be (min, max) in metres, got {aisle_range!r}") from None
    if not (MIN_AISLE <= lo <= hi <= 5.0):
        raise ValueError(
            f"aisle_range must satisfy {MIN_AISLE} <= min <= max <= 5.0 [m], got {(lo, hi)}"
        )
    return w, h, lo, hi


def random_layout(
    rng: np.random.Generator,
    *,
    width: float = 50.0,
    height: float = 30.0,
    aisle_range: tuple[float, float] = (1.2, 3.0),
) -> Layout:
    """A random warehouse on a ``width`` x ``height`` [m] floor.

    Parameters
    ----------
    rng : numpy.random.Generator
        The only source of randomness.
    width, height : float
        Floor size [m], at least 20 x 15.
    aisle_range : (float, float)
        Smallest and largest aisle width [m]; every aisle is drawn from it.

    Returns
    -------
    Layout
        Named ``"random"``, with docks, chargers, pick stations and the queries ``long``
        (south-west corner of the front aisle to the north-east corner of the rack area),
        ``medium`` (across the cross aisles and several rows) and ``short`` (between two
        neighbouring aisles).
    """
    w, h, lo, hi = _check(width, height, aisle_range)

    def aisle() -> float:
        return float(rng.uniform(lo, hi))

    shelves: list[Shelf] = []

    # Front apron along the dock wall (y = 0): staging areas, then a front aisle.
    apron = max(float(rng.uniform(3.0, 5.0)), OBJECT_H + lo + 0.6)
    # East side: a small-parts area of small shelves flush against the east wall.
    side = 0.0
    if w >= 30.0 and rng.random() < 0.7:
        side = float(rng.uniform(SMALL_LENGTH + max(lo, 2.0), SMALL_LENGTH + 4.5))
    west, east, top = aisle(), aisle(), aisle()
    x0, x1 = west, w - side - east

    # Cross aisles split the rack rows into blocks.
    span = x1 - x0
    n_cross = int(rng.integers(0, 3))
    while n_cross and (span - n_cross * hi) / (n_cross + 1) < 2 * MIN_BLOCK:
        n_cross -= 1
    cross_w = [aisle() for _ in range(n_cross)]
    usable = span - sum(cross_w)
    share = rng.dirichlet(np.full(n_cross + 1, 4.0))
    lengths = MIN_BLOCK + share * (usable - MIN_BLOCK * (n_cross + 1))
    blocks, bx = [], x0
    for i, length in enumerate(lengths):
        blocks.append((bx, bx + float(length)))
        bx += float(length) + (cross_w[i] if i < n_cross else 0.0)

    # Rack rows from the front aisle up; single or back to back; aisles between.
    p_double = float(rng.uniform(0.0, 0.6))
    rows: list[tuple[float, int]] = []
    y = apron
    while True:
        deep = 2 if rng.random() < p_double else 1
        if y + deep * RACK_DEPTH + top > h:
            deep = 1
        if y + RACK_DEPTH + top > h:
            break
        rows.append((y, deep))
        y += deep * RACK_DEPTH + aisle()
    bulk = len(rows) > 2 and rng.random() < 0.3  # fewer rows: bulk staging at the top
    if bulk:
        rows = rows[: len(rows) - int(rng.integers(1, min(2, len(rows) - 2) + 1))]

    p_gap = float(rng.uniform(0.0, 0.12))  # a rack missing
    p_split = float(rng.uniform(0.0, 0.25))  # a passage through a row
    for ry, deep in rows:
        for bx0, bx1 in blocks:
            parts = [(bx0, bx1)]
            g = aisle()
            if bx1 - bx0 >= 2 * 3.0 + g and rng.random() < p_split:
                cut = float(rng.uniform(bx0 + 3.0, bx1 - 3.0 - g))
                parts = [(bx0, cut), (cut + g, bx1)]
            for px0, px1 in parts:
                for rack in rack_row(px0, px1, ry, deep):
                    if rng.random() >= p_gap:
                        shelves.append(rack)

    # Bulk staging: a grid of object areas above the last row, aisles all round.
    if bulk:
        top_y = rows[-1][0] + rows[-1][1] * RACK_DEPTH
        gap = max(lo, 1.5)
        nx = int((x1 - x0 - OBJECT_W) // (OBJECT_W + gap)) + 1
        ny = int((h - top - top_y - gap - OBJECT_H) // (OBJECT_H + gap)) + 1
        for j in range(max(0, ny)):
            for i in range(max(0, nx)):
                cx = x0 + OBJECT_W / 2 + i * (OBJECT_W + gap)
                shelves.append(object_area(cx, top_y + gap + j * (OBJECT_H + gap)))
        if ny > 0 and nx > 0:
            top_y += gap + (ny - 1) * (OBJECT_H + gap) + OBJECT_H
    else:
        top_y = rows[-1][0] + rows[-1][1] * RACK_DEPTH

    # Docks along the south wall, staging object areas between them, chargers at the east.
    n_chargers = int(rng.integers(1, 5))
    charger_x = [w - 1.0 - 1.5 * i for i in range(n_chargers)]
    spacing = float(rng.uniform(4.5, 7.0))
    dock_x: list[float] = []
    x = x0 + 1.5
    while x <= min(x1, charger_x[-1] - 2.5) and len(dock_x) < 12:
        dock_x.append(x)
        x += spacing
    p_obj = float(rng.uniform(0.3, 1.0))
    second_line = apron >= OBJECT_H + 2 * lo + OBJECT_H + 1.0 and rng.random() < 0.5
    for a, b in itertools.pairwise(dock_x):
        if rng.random() < p_obj:
            shelves.append(object_area((a + b) / 2, 0.0))
            if second_line:
                shelves.append(object_area((a + b) / 2, OBJECT_H + lo))

    # Small-parts area.
    pick_pts: list[tuple[float, float]] = []
    if side:
        sx = w - SMALL_LENGTH
        pick_x = sx - min(1.0, (side - SMALL_LENGTH) / 2)
        y = apron + float(rng.uniform(0.0, 1.5))
        below = apron
        while True:
            deep = 2 if rng.random() < 0.5 else 1
            if y + deep * SMALL_DEPTH + lo > h:
                deep = 1
            if y + SMALL_DEPTH + lo > h:
                break
            shelves += [
                Shelf(ShelfKind.SMALL_SHELF, sx, y + k * SMALL_DEPTH, SMALL_LENGTH, SMALL_DEPTH)
                for k in range(deep)
            ]
            if y - below >= lo:
                pick_pts.append((pick_x, (below + y) / 2))
            below = y + deep * SMALL_DEPTH
            y = below + float(rng.uniform(lo, min(hi, 2.2)))
    # Aisle centre lines [m]: the front aisle, between rows, and the top aisle.
    tops = [ry + d * RACK_DEPTH for ry, d in rows]
    staging_top = 2 * OBJECT_H + lo if second_line else OBJECT_H
    aisle_y = [(staging_top + apron) / 2]
    aisle_y += [(t + nxt) / 2 for t, (nxt, _) in zip(tops[:-1], rows[1:], strict=True)]
    aisle_y.append((top_y + h) / 2)
    if not pick_pts:  # no small-parts area: pick stations in the east aisle
        pick_pts = [(x1 + east / 2, yy) for yy in (aisle_y[1:-1] or aisle_y[:1])[:3]]
    pick_pts = pick_pts[:4]

    pl = (
        places(PlaceKind.DOCK, "dock", [(x, DOCK_Y) for x in dock_x])
        + places(PlaceKind.PICK_STATION, "pick", pick_pts)
        + places(PlaceKind.CHARGER, "charger", [(x, CHARGER_Y) for x in charger_x])
    )
    mid = [(a + b) / 2 for a, b in blocks]
    i_short = 1 if len(aisle_y) >= 3 else 0
    x_short = blocks[0][0] + 0.75 * (blocks[0][1] - blocks[0][0])
    queries = {
        "long": ((west / 2, aisle_y[0]), (x1 + east / 2, aisle_y[-1])),
        "medium": ((mid[0], aisle_y[1]), (mid[-1] if len(mid) > 1 else x0 + 0.8 * span,
                                          aisle_y[(len(aisle_y) + 1) // 2])),
        "short": ((x_short, aisle_y[i_short]), (x_short, aisle_y[i_short + 1])),
    }
    return Layout(w, h, tuple(shelves), tuple(pl), queries, name="random")
