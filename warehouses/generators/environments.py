"""The thesis's Environments 2 and 3: a small open floor and a floor of narrow corridors.

The thesis gives no plans of these two; these are our reconstructions of what it says
("a smaller open layout"; "narrow passages and multiple turns"), built from the same
shelves as the warehouse. Both are deterministic. All distances in metres.
"""

from __future__ import annotations

import numpy as np

from ..layout import Layout, PlaceKind, Shelf, ShelfKind
from ._parts import (
    CHARGER_Y,
    DOCK_Y,
    RACK_DEPTH,
    RACK_LENGTH,
    SMALL_DEPTH,
    SMALL_LENGTH,
    object_area,
    places,
    rack_row,
)

OPEN_WIDTH, OPEN_HEIGHT = 20.0, 15.0  # [m]
CORRIDORS_WIDTH = 22.0  # [m]
CORRIDOR = 1.3  # [m] the narrow passages of Environment 3
CORRIDOR_ROWS = 5


def open_floor(rng: np.random.Generator) -> Layout:
    """Environment 2: a 20 m x 15 m open floor.

    A 3 x 2 grid of object areas in the middle (3 m apart and more), two small shelves
    against the north wall with a pick station in front of each, two docks on the south
    wall and a charger. Deterministic: ``rng`` is not used.
    """
    del rng
    w, h = OPEN_WIDTH, OPEN_HEIGHT
    shelves = [object_area(cx, cy - 0.44) for cy in (6.0, 9.5) for cx in (6.0, 10.0, 14.0)]
    small_x = (4.0, w - 4.0 - SMALL_LENGTH)
    shelves += [
        Shelf(ShelfKind.SMALL_SHELF, x, h - SMALL_DEPTH, SMALL_LENGTH, SMALL_DEPTH) for x in small_x
    ]
    pick_y = h - SMALL_DEPTH - 1.1
    pl = (
        places(PlaceKind.DOCK, "dock", [(5.0, DOCK_Y), (15.0, DOCK_Y)])
        + places(PlaceKind.PICK_STATION, "pick", [(x + SMALL_LENGTH / 2, pick_y) for x in small_x])
        + places(PlaceKind.CHARGER, "charger", [(w - 1.0, CHARGER_Y)])
    )
    queries = {
        "long": ((1.2, 1.2), (w - 1.2, pick_y)),
        "medium": ((2.0, 7.75), (18.0, 7.75)),
        "short": ((8.0, 4.5), (12.0, 11.0)),
    }
    return Layout(w, h, tuple(shelves), tuple(pl), queries, name="open")


def corridors(rng: np.random.Generator) -> Layout:
    """Environment 3: a 22 m x 18.5 m floor of 1.3 m corridors that snake through five racks.

    The pallet racks (17.74 m) stand alternately against the west and the east wall, so
    the one way from the dock (south-west) to the pick station (north-west) runs along
    every corridor and turns five times through the 4.26 m gaps at the rack ends.
    Deterministic: ``rng`` is not used.
    """
    del rng
    w = CORRIDORS_WIDTH
    pitch = RACK_DEPTH + CORRIDOR
    h = CORRIDOR_ROWS * pitch + CORRIDOR  # 18.5
    shelves: list[Shelf] = []
    for i in range(CORRIDOR_ROWS):
        x0 = 0.0 if i % 2 == 0 else w - RACK_LENGTH
        shelves += rack_row(x0, x0 + RACK_LENGTH, CORRIDOR + i * pitch)
    corridor_y = [CORRIDOR / 2 + i * pitch for i in range(CORRIDOR_ROWS + 1)]
    pl = (
        places(PlaceKind.DOCK, "dock", [(1.0, corridor_y[0])])
        + places(PlaceKind.PICK_STATION, "pick", [(1.0, corridor_y[-1])])
        + places(PlaceKind.CHARGER, "charger", [(w - 1.0, corridor_y[0])])
    )
    queries = {
        "long": ((1.0, corridor_y[0]), (1.0, corridor_y[-1])),
        "medium": ((2.0, corridor_y[1]), (11.0, corridor_y[4])),
        "short": ((11.0, corridor_y[2]), (11.0, corridor_y[3])),
    }
    return Layout(w, h, tuple(shelves), tuple(pl), queries, name="corridors")
