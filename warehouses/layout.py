"""A warehouse layout as frozen dataclasses in metres: floor, shelves, named places, queries.

The world frame is the one of :mod:`planners.coords`: ``x`` along the floor's ``width``,
``y`` along its ``height``, origin (0, 0) at the lower-left corner of the floor. Every
shelf is an axis-aligned rectangle given by its lower-left corner and its size.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from enum import Enum
from types import MappingProxyType
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from planners.validation import number

from .raster import cells_argument, grid_shape, rasterize

if TYPE_CHECKING:
    import planners

    Inflation = planners.ThesisInflation | planners.Nav2Inflation

__all__ = ["Layout", "Place", "PlaceKind", "Point", "Query", "Shelf", "ShelfKind"]

Point = tuple[float, float]
"""A world point ``(x, y)`` [m]."""

Query = tuple[Point, Point]
"""A named test query: ``(start_xy, goal_xy)`` [m]."""

_EPS = 1e-9  # [m] tolerance for "inside the floor"


class ShelfKind(Enum):
    """What a rectangle on the floor is. All kinds are obstacles for the robot."""

    LARGE_SHELF = "large_shelf"
    """A pallet rack, 2.14 m x 17.74 m in the thesis (37.96 m^2; the thesis states 38.02)."""
    SMALL_SHELF = "small_shelf"
    """A small shelving unit or bench, 3.90 m x 0.68 m in the thesis (2.66 m^2)."""
    OBJECT_AREA = "object_area"
    """A staging area of small packages, 1.27 m x 0.88 m in the thesis (1.12 m^2)."""


class PlaceKind(Enum):
    """What a named place is; robots start and end their trips at places."""

    DOCK = "dock"
    PICK_STATION = "pick_station"
    CHARGER = "charger"


# Nominal sizes [m] (size along the shelf's long side first) from the thesis.
LARGE_SHELF_SIZE = (17.74, 2.14)
SMALL_SHELF_SIZE = (3.90, 0.68)
OBJECT_AREA_SIZE = (1.27, 0.88)


def _finite(name: str, v: object) -> float:
    return number(name, v)


@dataclass(frozen=True)
class Shelf:
    """An axis-aligned rectangular obstacle on the floor.

    Parameters
    ----------
    kind : ShelfKind
        Large shelf (pallet rack), small shelf or object area.
    x, y : float
        Lower-left corner [m].
    w : float
        Size along x [m], > 0.
    h : float
        Size along y [m], > 0.

    Examples
    --------
    >>> s = Shelf(ShelfKind.SMALL_SHELF, 1.0, 2.0, 3.90, 0.68)
    >>> round(s.area, 2), s.x1
    (2.65, 4.9)
    """

    kind: ShelfKind
    x: float
    y: float
    w: float
    h: float

    def __post_init__(self) -> None:
        if not isinstance(self.kind, ShelfKind):
            raise ValueError(f"shelf kind must be a ShelfKind, got {self.kind!r}")
        for name in ("x", "y", "w", "h"):
            object.__setattr__(self, name, _finite(f"shelf {name}", getattr(self, name)))
        if self.w <= 0 or self.h <= 0:
            raise ValueError(f"shelf size must be > 0 m, got w={self.w}, h={self.h}")

    @property
    def x1(self) -> float:
        """Right edge [m]."""
        return self.x + self.w

    @property
    def y1(self) -> float:
        """Top edge [m]."""
        return self.y + self.h

    @property
    def area(self) -> float:
        """Floor area [m^2]."""
        return self.w * self.h

    @property
    def center(self) -> Point:
        """Centre ``(x, y)`` [m]."""
        return (self.x + self.w / 2, self.y + self.h / 2)


@dataclass(frozen=True)
class Place:
    """A named point on the floor where robots start or end a trip.

    Parameters
    ----------
    name : str
        Unique within a layout, e.g. ``"dock_1"``.
    kind : PlaceKind
        Dock, pick station or charger.
    x, y : float
        Position [m].

    Examples
    --------
    >>> Place("charger_1", PlaceKind.CHARGER, 41.5, 1.2).xy
    (41.5, 1.2)
    """

    name: str
    kind: PlaceKind
    x: float
    y: float

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise ValueError(f"place name must be a non-empty str, got {self.name!r}")
        if not isinstance(self.kind, PlaceKind):
            raise ValueError(f"place kind must be a PlaceKind, got {self.kind!r}")
        object.__setattr__(self, "x", _finite("place x", self.x))
        object.__setattr__(self, "y", _finite("place y", self.y))

    @property
    def xy(self) -> Point:
        """Position ``(x, y)`` [m]."""
        return (self.x, self.y)


def _freeze_queries(queries: Mapping[str, Query]) -> Mapping[str, Query]:
    if not isinstance(queries, Mapping):
        raise ValueError(f"queries must be a mapping name -> (start_xy, goal_xy), got {queries!r}")
    out: dict[str, Query] = {}
    for name, q in queries.items():
        try:
            (sx, sy), (gx, gy) = q
        except (TypeError, ValueError):
            raise ValueError(
                f"query {name!r} must be ((x, y), (x, y)) in metres, got {q!r}"
            ) from None
        out[str(name)] = (
            (_finite("query x", sx), _finite("query y", sy)),
            (_finite("query x", gx), _finite("query y", gy)),
        )
    return MappingProxyType(out)


@dataclass(frozen=True)
class Layout:
    """A warehouse floor: its size, its shelves, its named places and its test queries.

    Everything is in metres in the world frame of :mod:`planners.coords` (x along
    ``width``, y along ``height``, origin at the floor's lower-left corner). Make layouts
    with :func:`warehouses.generate`; rasterise them with :meth:`to_occupancy` and
    :meth:`to_costmap`.

    Parameters
    ----------
    width : float
        Floor extent along x [m] (50.0 for the thesis warehouse).
    height : float
        Floor extent along y [m] (30.0 for the thesis warehouse).
    shelves : tuple of Shelf
        Obstacles, each inside the floor.
    places : tuple of Place
        Named places (docks, pick stations, chargers), each inside the floor; unique names.
    queries : mapping str -> ((x, y), (x, y))
        Named start/goal pairs [m]; generated layouts carry ``"long"``, ``"medium"`` and
        ``"short"`` (the thesis's Tests 1 to 3). Stored read-only.
    name : str
        Which generator made it (``"thesis"``, ``"random"``, ...), or ``"custom"``.

    Examples
    --------
    >>> lay = Layout(10.0, 6.0, shelves=(Shelf(ShelfKind.OBJECT_AREA, 4, 2, 1.27, 0.88),))
    >>> lay.to_occupancy(0.5).shape
    (12, 20)
    """

    width: float
    height: float
    shelves: tuple[Shelf, ...] = ()
    places: tuple[Place, ...] = ()
    queries: Mapping[str, Query] = field(default_factory=dict)
    name: str = "custom"

    def __post_init__(self) -> None:
        w = _finite("layout width", self.width)
        h = _finite("layout height", self.height)
        if w <= 0 or h <= 0:
            raise ValueError(f"floor size must be > 0 m, got width={w}, height={h}")
        object.__setattr__(self, "width", w)
        object.__setattr__(self, "height", h)
        shelves = tuple(self.shelves)
        for s in shelves:
            if not isinstance(s, Shelf):
                raise ValueError(f"shelves must be Shelf objects, got {s!r}")
            if s.x < -_EPS or s.y < -_EPS or s.x1 > w + _EPS or s.y1 > h + _EPS:
                raise ValueError(f"{s} is not inside the {w} m x {h} m floor")
        places = tuple(self.places)
        names: set[str] = set()
        for p in places:
            if not isinstance(p, Place):
                raise ValueError(f"places must be Place objects, got {p!r}")
            if not (0 <= p.x <= w and 0 <= p.y <= h):
                raise ValueError(f"place {p.name!r} at {p.xy} is not inside the floor")
            if p.name in names:
                raise ValueError(f"place name {p.name!r} is used twice")
            names.add(p.name)
        object.__setattr__(self, "shelves", shelves)
        object.__setattr__(self, "places", places)
        object.__setattr__(self, "queries", _freeze_queries(self.queries))
        for qname, (start, goal) in self.queries.items():
            for x, y in (start, goal):
                if not (0 <= x <= w and 0 <= y <= h):
                    raise ValueError(f"query {qname!r} point {(x, y)} is not inside the floor")

    def __reduce__(self) -> tuple:
        # The read-only queries mapping does not pickle; rebuild through __init__.
        return (
            type(self),
            (self.width, self.height, self.shelves, self.places, dict(self.queries), self.name),
        )

    def __hash__(self) -> int:
        return hash(
            (self.width, self.height, self.shelves, self.places,
             tuple(sorted(self.queries.items())), self.name)
        )

    # -- look-ups ------------------------------------------------------------------------

    def place(self, name: str) -> Place:
        """The place called ``name``; ``KeyError`` listing the names if there is none."""
        for p in self.places:
            if p.name == name:
                return p
        raise KeyError(f"no place {name!r}; places: {', '.join(p.name for p in self.places)}")

    def places_of(self, kind: PlaceKind) -> tuple[Place, ...]:
        """The places of one kind, in layout order."""
        return tuple(p for p in self.places if p.kind is kind)

    def shelves_of(self, kind: ShelfKind) -> tuple[Shelf, ...]:
        """The shelves of one kind, in layout order."""
        return tuple(s for s in self.shelves if s.kind is kind)

    @property
    def area(self) -> float:
        """Floor area [m^2]."""
        return self.width * self.height

    # -- grids -----------------------------------------------------------------------------

    def grid_shape(self, resolution: float = 0.05) -> tuple[int, int]:
        """``(rows, cols)`` of this floor's grids at ``resolution`` [m/cell]."""
        return grid_shape(self.width, self.height, resolution)

    def to_occupancy(self, resolution: float = 0.05) -> NDArray[np.bool_]:
        """Rasterise to a bool grid (True = occupied) with a one-cell outer wall.

        Rows run along y and columns along x, as in :mod:`planners.coords`; the thesis
        floor at 0.05 m/cell is 600 x 1000. See :func:`warehouses.raster.rasterize`.
        """
        return rasterize(self, resolution)

    def to_costmap(
        self, resolution: float = 0.05, inflation_cells: int = 5, inscribed_radius: float = 0.0,
        *, inflation: Inflation | None = None, inflation_radius: int | None = None,
    ) -> planners.Costmap:
        """The costmap of this floor under the thesis's inflation.

        Parameters
        ----------
        resolution : float
            Cell size [m/cell].
        inflation_cells : int
            Inflation radius [cells] (the thesis's slider, 0..20, default 5).
        inscribed_radius : float
            Cells within this distance [m] of an obstacle get 253 (inscribed); pass the
            robot's radius. 0 marks none (the thesis).
        inflation : planners.ThesisInflation or planners.Nav2Inflation, optional
            The inflation itself, instead of ``inflation_cells`` and ``inscribed_radius``.
        inflation_radius : int, optional
            Deprecated name of ``inflation_cells`` (the unit is cells).

        Returns
        -------
        planners.Costmap
            Origin (0, 0): ``planners.Costmap.from_occupancy(self.to_occupancy(resolution),
            inflation=planners.ThesisInflation(inflation_cells, inscribed_radius))``.
        """
        import planners

        if inflation is None:
            inflation = planners.ThesisInflation(
                radius=cells_argument(inflation_cells, inflation_radius),
                inscribed_radius=inscribed_radius,
            )
        return planners.Costmap.from_occupancy(
            self.to_occupancy(resolution), resolution=float(resolution), inflation=inflation
        )
