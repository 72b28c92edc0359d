"""The thesis's Environment 1: the 30 m x 50 m warehouse (deterministic).

Plan view, x along the 50 m side, y along the 30 m side, dock wall at the bottom::

    y=30 +--------------------------------------------------+
         |  top aisle                                 [ss]  |
         |  [====== rack ======]   [====== rack ======] [ss]|  aisle 3
         |  [====== rack ======] c [====== rack ======] [ss]|  (back to back)
         |  [====== rack ======] r [====== rack ======]     |  aisle 2
         |  [====== rack ======] o [====== rack ======] [ss]|  (back to back)
         |  [====== rack ======] s [====== rack ======] [ss]|  aisle 1
         |  [====== rack ======] s [====== rack ======] [ss]|
         |  front aisle                                 P [o]|
         |    [o]   [o]   [o]   [o]   [o]    (staging)  P [o]|
    y=0  +-D-[o]-D-[o]-D-[o]-D-[o]-D-[o]-D-----C-C-C-C--P [o]+
        x=0                                                x=50

Two blocks of pallet racks (2.14 m x 17.74 m, 12 racks: a single row, two back-to-back
double rows, a single row) with 2.72 m aisles between rows, a 3 m cross aisle between the
blocks and 2.5 m side, front and top aisles; six dock doors with staging object areas
(1.27 m x 0.88 m) between them on the dock wall and a second staging line in front; four
chargers; a small-parts area of small shelves (3.90 m x 0.68 m, flush against the east
wall); three pick stations with their object areas. All distances in metres.
"""

from __future__ import annotations

import itertools

import numpy as np

from ..layout import Layout, PlaceKind, Shelf, ShelfKind
from ._parts import (
    CHARGER_Y,
    DOCK_Y,
    OBJECT_H,
    RACK_DEPTH,
    RACK_LENGTH,
    SMALL_DEPTH,
    SMALL_LENGTH,
    object_area,
    places,
    rack_row,
)

WIDTH, HEIGHT = 50.0, 30.0  # [m]
SIDE_AISLE = 2.5  # [m] west, front-to-racks and top aisles
CROSS_AISLE = 3.0  # [m]
RACK_AISLE = 2.72  # [m] between rack rows
FIRST_ROW_Y = 6.5  # [m]
ROW_DEPTHS = (1, 2, 2, 1)  # racks per row, back to back
BLOCK_X = (SIDE_AISLE, SIDE_AISLE + RACK_LENGTH + CROSS_AISLE)  # [m] 2.5, 23.24
DOCK_X = (4.0, 10.0, 16.0, 22.0, 28.0, 34.0)  # [m]
STAGING_Y = 3.2  # [m] lower edge of the second staging line
CHARGER_X = (39.5, 41.0, 42.5, 44.0)  # [m]
PICK_Y = (2.6, 5.4, 8.2)  # [m]
SMALL_X = WIDTH - SMALL_LENGTH  # [m] flush against the east wall
SMALL_ROWS = ((10.5, 2), (13.86, 2), (17.22, 2), (20.58, 2), (23.94, 2), (27.3, 1))  # (y, deep)


def _row_ys() -> list[float]:
    ys, y = [], FIRST_ROW_Y
    for deep in ROW_DEPTHS:
        ys.append(y)
        y += deep * RACK_DEPTH + RACK_AISLE
    return ys


def thesis(rng: np.random.Generator) -> Layout:
    """The thesis warehouse: 50 m x 30 m, 12 pallet racks, 11 small shelves, 13 object areas.

    Deterministic: ``rng`` is not used. Places: ``dock_1..6`` on the south (y = 0) wall,
    ``charger_1..4`` beside them, ``pick_1..3`` on the east wall. Queries (the thesis's
    Tests 1 to 3): ``long`` from dock 1 to the far end of the top aisle, ``medium`` from
    aisle 1 of the west block to aisle 2 of the east block, ``short`` between two
    neighbouring aisles of the west block.
    """
    del rng
    shelves: list[Shelf] = []
    rows = _row_ys()
    for y, deep in zip(rows, ROW_DEPTHS, strict=True):
        for bx in BLOCK_X:
            shelves += rack_row(bx, bx + RACK_LENGTH, y, deep)
    # Staging on the dock wall between the doors, and a second staging line in front.
    mids = [(a + b) / 2 for a, b in itertools.pairwise(DOCK_X)]
    shelves += [object_area(cx, 0.0) for cx in mids]
    shelves += [object_area(cx, STAGING_Y) for cx in mids]
    # Small-parts area: small shelves flush against the east wall.
    for y, deep in SMALL_ROWS:
        shelves += [
            Shelf(ShelfKind.SMALL_SHELF, SMALL_X, y + k * SMALL_DEPTH, SMALL_LENGTH, SMALL_DEPTH)
            for k in range(deep)
        ]
    # Pick stations, each with an object area (outgoing packages) against the east wall.
    shelves += [
        Shelf(ShelfKind.OBJECT_AREA, WIDTH - OBJECT_H, py - 0.635, OBJECT_H, 1.27) for py in PICK_Y
    ]
    top_of_racks = rows[-1] + ROW_DEPTHS[-1] * RACK_DEPTH  # 27.5
    aisle_y = [r + d * RACK_DEPTH + RACK_AISLE / 2 for r, d in zip(rows, ROW_DEPTHS, strict=True)]
    top_aisle_y = (top_of_racks + HEIGHT) / 2  # 28.75
    pl = (
        places(PlaceKind.DOCK, "dock", [(x, DOCK_Y) for x in DOCK_X])
        + places(PlaceKind.PICK_STATION, "pick", [(WIDTH - OBJECT_H - 1.22, y) for y in PICK_Y])
        + places(PlaceKind.CHARGER, "charger", [(x, CHARGER_Y) for x in CHARGER_X])
    )
    queries = {
        "long": ((DOCK_X[0], DOCK_Y), (45.0, top_aisle_y)),
        "medium": ((8.0, aisle_y[0]), (30.0, aisle_y[1])),
        "short": ((17.0, aisle_y[1]), (17.0, aisle_y[2])),
    }
    return Layout(WIDTH, HEIGHT, tuple(shelves), tuple(pl), queries, name="thesis")
