"""Rasterising a layout: shelves (rectangles in metres) to a bool occupancy grid.

A rectangle ``[x, x + w) x [y, y + h)`` covers the columns ``round(x / res)`` to
``round((x + w) / res)`` (exclusive) and the rows likewise from ``y``: round(w / res) x
round(h / res) cells, give or take one. Edges are rounded, not sizes, so shelves that touch
in metres touch on the grid, and an aisle of ``a`` metres is never narrower than
``floor(a / res)`` cells. The outer ring of cells is the floor's wall.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

__all__ = ["grid_shape", "rasterize", "shelf_cells"]

_ROUND_EPS = 1e-6  # [cells]: 2.5 / 0.05 may be 49.999999; round it as 50
#: The largest grid (rows x cols) a layout is rasterised to or a map image may declare:
#: 10^8 cells (10,000 x 10,000) hold about 1 GB of grids and inflation buffers.
MAX_GRID_CELLS = 100_000_000


class Rect(Protocol):
    """What rasterising reads of a shelf: its edges [m] (a :class:`~warehouses.Shelf`)."""

    @property
    def x(self) -> float: ...
    @property
    def x1(self) -> float: ...
    @property
    def y(self) -> float: ...
    @property
    def y1(self) -> float: ...


class Floor(Protocol):
    """What rasterising reads of a floor: its size [m] and shelves (a
    :class:`~warehouses.Layout`). This module knows no layout class, so the layout
    module can use it without an import cycle."""

    @property
    def width(self) -> float: ...
    @property
    def height(self) -> float: ...
    @property
    def shelves(self) -> Sequence[Rect]: ...


def cells_argument(inflation_cells: int, inflation_radius: int | None) -> int:
    """``inflation_cells``, or the deprecated keyword ``inflation_radius`` [cells] when
    it is given (with a DeprecationWarning)."""
    if inflation_radius is None:
        return inflation_cells
    import warnings

    warnings.warn("inflation_radius= [cells] is deprecated; pass inflation_cells=",
                  DeprecationWarning, stacklevel=3)
    return inflation_radius


def _check_resolution(resolution: float) -> float:
    if isinstance(resolution, bool) or not isinstance(
        resolution, (int, float, np.integer, np.floating)
    ):
        raise ValueError(f"resolution must be a number of m/cell, got {resolution!r}")
    res = float(resolution)
    if not math.isfinite(res) or res <= 0:
        raise ValueError(f"resolution must be finite and > 0 m/cell, got {resolution!r}")
    return res


def _edge(v: NDArray[np.float64] | float, res: float) -> NDArray[np.int64]:
    return np.floor(np.asarray(v, dtype=np.float64) / res + 0.5 + _ROUND_EPS).astype(np.int64)


def grid_shape(width: float, height: float, resolution: float) -> tuple[int, int]:
    """``(rows, cols)`` of a ``width`` x ``height`` [m] floor at ``resolution`` [m/cell].

    Examples
    --------
    >>> grid_shape(50.0, 30.0, 0.05)
    (600, 1000)
    """
    res = _check_resolution(resolution)
    rows_f, cols_f = float(height) / res, float(width) / res
    if rows_f * cols_f > MAX_GRID_CELLS:
        finest = math.sqrt(width * height / MAX_GRID_CELLS)
        raise ValueError(
            f"resolution {res:g} m/cell gives a {width:g} m x {height:g} m floor "
            f"{rows_f * cols_f:.3g} cells, above the limit of {MAX_GRID_CELLS:,} "
            f"(use a resolution of at least {finest:.2g} m/cell)"
        )
    rows, cols = int(_edge(height, res)), int(_edge(width, res))
    if rows < 3 or cols < 3:
        raise ValueError(
            f"resolution {res} m/cell is too coarse for a {width} m x {height} m floor "
            f"({rows} x {cols} cells; at least 3 x 3 needed for the wall and a free cell)"
        )
    return rows, cols


def shelf_cells(shelf: Rect, resolution: float) -> tuple[slice, slice]:
    """The ``(rows, cols)`` slices a shelf covers at ``resolution`` [m/cell].

    Examples
    --------
    >>> from warehouses import Shelf, ShelfKind
    >>> shelf_cells(Shelf(ShelfKind.LARGE_SHELF, 2.5, 6.5, 17.74, 2.14), 0.05)
    (slice(130, 173, None), slice(50, 405, None))
    """
    res = _check_resolution(resolution)
    c0, c1, r0, r1 = (int(v) for v in _edge(np.array([shelf.x, shelf.x1, shelf.y, shelf.y1]), res))
    return slice(r0, r1), slice(c0, c1)


def rasterize(layout: Floor, resolution: float = 0.05) -> NDArray[np.bool_]:
    """Occupancy grid of a layout: True on shelves and on the one-cell outer wall.

    Parameters
    ----------
    layout : Layout (any :class:`Floor`)
        The floor.
    resolution : float
        Cell size [m/cell].

    Returns
    -------
    ndarray of bool, shape (rows, cols)
        ``rows = round(height / res)`` along y, ``cols = round(width / res)`` along x;
        cell ``(r, c)`` has its centre at ``((c + 0.5) res, (r + 0.5) res)``.

    Examples
    --------
    >>> from warehouses import generate
    >>> occ = rasterize(generate("thesis"), 0.05)
    >>> occ.shape, bool(occ[0].all() and occ[:, -1].all()), bool(occ[300, 430])
    ((600, 1000), True, False)
    """
    res = _check_resolution(resolution)
    rows, cols = grid_shape(layout.width, layout.height, res)
    occ = np.zeros((rows, cols), dtype=bool)
    if layout.shelves:
        box = np.array([(s.x, s.x1, s.y, s.y1) for s in layout.shelves], dtype=np.float64)
        e = _edge(box, res)
        e[:, 0:2] = np.clip(e[:, 0:2], 0, cols)
        e[:, 2:4] = np.clip(e[:, 2:4], 0, rows)
        for c0, c1, r0, r1 in e.tolist():
            occ[r0:r1, c0:c1] = True
    occ[0, :] = occ[-1, :] = True
    occ[:, 0] = occ[:, -1] = True
    return occ
