"""The coarse grid: square cells where a robot's disc fits with margin, and their
4-connected graph (the MAPF graph of the fleet).

A coarse cell of side ``s`` is *free* when a disc of the robot's radius placed anywhere
in the closed square touches no blocked fine cell and stays on the fine grid. The segment
between the centres of two 4-neighbouring free cells lies in their union, so a disc
anywhere on it touches nothing either. Only the largest connected set of free cells is
kept (every goal is reachable from every cell).

Coarse cells are ``(row, col)`` like fine cells, row 0 the lowest y; cell ``(i, j)``
covers ``[x0 + j s, x0 + (j + 1) s] x [y0 + i s, y0 + (i + 1) s]`` with ``(x0, y0)`` the
grid's ``origin`` [m].
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.ndimage import label

from planners.mapf.problem import Graph

from ._kernels import coarse_free
from .errors import CoordinationError
from .interface import FleetMap

__all__ = ["CoarseGrid", "Coverage", "build_coarse_grid", "coverage"]


@dataclass(frozen=True, eq=False)
class CoarseGrid:
    """A coarse grid over a fleet map.

    Attributes
    ----------
    size : float
        Cell side [m].
    origin : tuple of float
        World ``(x, y)`` [m] of the outer corner of coarse cell ``(0, 0)``.
    free : ndarray of bool, shape (R, C)
        The cells of the graph (free and in the largest connected set).
    graph : planners.mapf.problem.Graph
        The 4-connected graph of ``free`` (vertex ids, neighbours).
    centres : ndarray of float64, shape (V, 2)
        World ``(x, y)`` [m] of each vertex's cell centre.
    robot_radius : float
        [m].
    tolerance : float
        The tracking tolerance [m] the safety argument allows: ``(size - 2 robot_radius -
        margin) / 2``.
    """

    size: float
    origin: tuple[float, float]
    free: NDArray[np.bool_]
    graph: Graph
    centres: NDArray[np.float64]
    robot_radius: float
    tolerance: float

    @property
    def shape(self) -> tuple[int, int]:
        return (int(self.free.shape[0]), int(self.free.shape[1]))

    @property
    def n_cells(self) -> int:
        return self.graph.n_vertices

    def cell_of(self, position: ArrayLike) -> tuple[int, int] | None:
        """The free coarse cell ``(row, col)`` holding world ``position`` [m], or None
        off the graph. A point on a shared edge belongs to the higher row / column."""
        p = _point(position)
        col = int(np.floor((p[0] - self.origin[0]) / self.size))
        row = int(np.floor((p[1] - self.origin[1]) / self.size))
        r, c = self.shape
        if 0 <= row < r and 0 <= col < c and self.free[row, col]:
            return (row, col)
        return None

    def vertex_of(self, position: ArrayLike) -> int:
        """The graph vertex holding ``position``, or -1 off the graph."""
        rc = self.cell_of(position)
        return -1 if rc is None else int(self.graph.index[rc])

    def snap_vertex(self, position: ArrayLike) -> int:
        """The vertex whose centre is nearest ``position`` (ties: the lower id)."""
        p = _point(position)
        d2 = ((self.centres - p) ** 2).sum(axis=1)
        return int(np.argmin(d2))

    def snap(self, position: ArrayLike) -> NDArray[np.float64]:
        """The nearest free coarse-cell centre to ``position`` [m] (a copy)."""
        return self.centres[self.snap_vertex(position)].copy()


def _point(position: ArrayLike) -> NDArray[np.float64]:
    p = np.asarray(position, dtype=np.float64)
    if p.shape != (2,) or not np.isfinite(p).all():
        raise CoordinationError(f"a position must be a finite world (x, y) [m], got "
                                f"{position!r}")
    return p


def _free_cells(fm: FleetMap, size: float, origin: tuple[float, float], shape,
                radius: float) -> NDArray[np.bool_]:
    out = np.zeros(shape, dtype=np.bool_)
    coarse_free(np.ascontiguousarray(fm.blocked), float(fm.resolution), float(fm.origin[0]),
                float(fm.origin[1]), origin[0], origin[1], size, radius, out)
    return out


def _largest_component(free: NDArray[np.bool_]) -> NDArray[np.bool_]:
    lab, n = label(free)  # 4-connectivity
    if n == 0:
        return free
    counts = np.bincount(lab.ravel())[1:]
    return lab == (1 + int(np.argmax(counts)))


def build_coarse_grid(fleet_map: FleetMap, cell_size: float = 0.8, *,
                      margin: float = 0.0, offset: tuple[float, float] | None = None,
                      align_steps: int = 4) -> CoarseGrid:
    """Derive the coarse grid of ``fleet_map``.

    Parameters
    ----------
    fleet_map : FleetMap
    cell_size : float
        Coarse cell side [m]; at least ``2 robot_radius + margin`` plus twice a useful
        tracking tolerance (0.8 m for a 0.3 m robot leaves 0.1 m).
    margin : float
        Extra distance [m] kept between two robots' discs (and between a disc and an
        obstacle) when every robot keeps the tolerance.
    offset : tuple of float, optional
        Shift [m] of the coarse grid from the fine grid's origin, each in
        ``[0, cell_size)``. None tries ``align_steps ** 2`` shifts and keeps the one with
        the most cells in the graph.
    align_steps : int
        Shifts tried per axis when ``offset`` is None.

    Returns
    -------
    CoarseGrid

    Raises
    ------
    CoordinationError
        A cell too small for the robot and margin, a bad offset, or no free cell.

    Examples
    --------
    >>> import numpy as np
    >>> blocked = np.zeros((40, 60), bool); blocked[[0, -1], :] = True
    >>> blocked[:, [0, -1]] = True
    >>> fm = FleetMap(blocked, 0.05, (0.0, 0.0), 0.3)
    >>> g = build_coarse_grid(fm, 0.8, offset=(0.0, 0.0))
    >>> g.shape, g.n_cells, round(g.tolerance, 3)
    ((2, 3), 2, 0.1)
    """
    if not isinstance(fleet_map, FleetMap):
        raise CoordinationError(f"fleet_map must be a FleetMap, got "
                                f"{type(fleet_map).__name__}")
    r = float(fleet_map.robot_radius)
    size = _positive("cell_size", cell_size)
    if isinstance(margin, bool) or not np.isfinite(margin) or margin < 0:
        raise CoordinationError(f"margin must be a finite number >= 0 [m], got {margin!r}")
    tol = (size - 2 * r - margin) / 2
    if tol <= 0:
        raise CoordinationError(
            f"cell_size {size} m leaves no tracking tolerance for a robot of radius {r} m "
            f"with margin {margin} m: it must exceed 2 r + margin = {2 * r + margin} m")
    h, w = fleet_map.blocked.shape
    res = float(fleet_map.resolution)
    ox, oy = (float(v) for v in fleet_map.origin)
    if offset is None:
        if isinstance(align_steps, bool) or not isinstance(align_steps, (int, np.integer)) \
                or align_steps < 1:
            raise CoordinationError(f"align_steps must be an int >= 1, got {align_steps!r}")
        shifts = [(size * a / align_steps, size * b / align_steps)
                  for b in range(align_steps) for a in range(align_steps)]
    else:
        off = np.asarray(offset, dtype=float)
        if off.shape != (2,) or not np.isfinite(off).all() or (off < 0).any() or \
                (off >= size).any():
            raise CoordinationError(f"offset must be (dx, dy) [m] in [0, {size}), got "
                                    f"{offset!r}")
        shifts = [(float(off[0]), float(off[1]))]
    best = None
    for dx, dy in shifts:
        org = (ox + dx, oy + dy)
        shape = (int(np.floor((h * res - dy) / size)), int(np.floor((w * res - dx) / size)))
        if shape[0] < 1 or shape[1] < 1:
            continue
        free = _largest_component(_free_cells(fleet_map, size, org, shape, r + margin))
        n = int(free.sum())
        if best is None or n > best[0]:
            best = (n, org, free)
    if best is None or best[0] == 0:
        raise CoordinationError(
            f"no coarse cell of {size} m fits a disc of radius {r + margin} m on this map")
    _, org, free = best
    graph = Graph.from_grid(~free)
    cells = graph.cells.astype(np.float64)
    centres = np.stack([org[0] + (cells[:, 1] + 0.5) * size,
                        org[1] + (cells[:, 0] + 0.5) * size], axis=1)
    return CoarseGrid(size, org, free, graph, np.ascontiguousarray(centres), r, tol)


def _positive(name: str, v: object) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)) \
            or not np.isfinite(v) or v <= 0:
        raise CoordinationError(f"{name} must be a finite number > 0, got {v!r}")
    return float(v)


@dataclass(frozen=True)
class Coverage:
    """How much of the floor the coarse graph covers.

    Attributes
    ----------
    free_area : float
        Free floor [m^2] (free fine cells).
    disc_area : float
        Floor [m^2] where a robot's centre can be (fine cells whose centre is farther
        than the robot's radius from every obstacle).
    graph_area : float
        Area [m^2] of the graph's cells.
    n_cells : int
    """

    free_area: float
    disc_area: float
    graph_area: float
    n_cells: int

    @property
    def of_free(self) -> float:
        return self.graph_area / self.free_area if self.free_area else 0.0

    @property
    def of_disc(self) -> float:
        return self.graph_area / self.disc_area if self.disc_area else 0.0


def coverage(fleet_map: FleetMap, grid: CoarseGrid) -> Coverage:
    """The floor areas the coarse graph covers (see :class:`Coverage`)."""
    from scipy.ndimage import distance_transform_edt

    res = float(fleet_map.resolution)
    free = ~fleet_map.blocked
    # distance from a fine cell's centre to the nearest obstacle square: the EDT between
    # centres minus half a cell (a lower bound; exact along rows and columns)
    clearance = distance_transform_edt(free) * res - 0.5 * res
    disc = free & (clearance > fleet_map.robot_radius)
    return Coverage(float(free.sum()) * res * res, float(disc.sum()) * res * res,
                    grid.n_cells * grid.size ** 2, grid.n_cells)
