"""Building blocks shared by the generators (private): rack rows, dock lines, aisles."""

from __future__ import annotations

import math

from ..layout import (
    LARGE_SHELF_SIZE,
    OBJECT_AREA_SIZE,
    SMALL_SHELF_SIZE,
    Place,
    PlaceKind,
    Shelf,
    ShelfKind,
)

RACK_LENGTH, RACK_DEPTH = LARGE_SHELF_SIZE  # [m] 17.74 x 2.14
SMALL_LENGTH, SMALL_DEPTH = SMALL_SHELF_SIZE  # [m] 3.90 x 0.68
OBJECT_W, OBJECT_H = OBJECT_AREA_SIZE  # [m] 1.27 x 0.88

DOCK_Y = 1.2  # [m] a robot's spot at a dock door, from the dock wall
CHARGER_Y = 0.9  # [m] a robot's spot on a charging plate, from the wall


def rack_row(x0: float, x1: float, y: float, deep: int = 1) -> list[Shelf]:
    """Pallet racks covering ``[x0, x1]`` from ``y`` up, ``deep`` racks back to back.

    A row longer than one rack (17.74 m) is split into equal racks that touch end to end.
    """
    length = x1 - x0
    n = max(1, math.ceil(length / RACK_LENGTH - 1e-9))
    seg = length / n
    return [
        Shelf(ShelfKind.LARGE_SHELF, x0 + i * seg, y + k * RACK_DEPTH, seg, RACK_DEPTH)
        for k in range(deep)
        for i in range(n)
    ]


def object_area(cx: float, y: float, *, rotated: bool = False) -> Shelf:
    """An object area centred on ``cx`` along x with its lower edge at ``y``."""
    w, h = (OBJECT_H, OBJECT_W) if rotated else (OBJECT_W, OBJECT_H)
    return Shelf(ShelfKind.OBJECT_AREA, cx - w / 2, y, w, h)


def places(kind: PlaceKind, prefix: str, points: list[tuple[float, float]]) -> list[Place]:
    """Places ``prefix_1``, ``prefix_2``, ... at ``points``."""
    return [Place(f"{prefix}_{i}", kind, x, y) for i, (x, y) in enumerate(points, start=1)]
