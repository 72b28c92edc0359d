"""The MAPF instance: a checked grid, starts and goals, its graph and distance tables."""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._kernels.bfs import bfs_tables
from .errors import MAPFInputError
from .heuristics import HEURISTICS

__all__ = ["Graph", "Problem", "make_problem"]

#: Moves as (d_row, d_col), in the order the kernels try them: up, down, left, right.
MOVES = np.array([(-1, 0), (1, 0), (0, -1), (0, 1)], dtype=np.int64)


@dataclass(frozen=True, eq=False)
class Graph:
    """The 4-connected graph of a grid's free cells.

    Attributes
    ----------
    index : ndarray of int32, shape (H, W)
        Vertex id of each cell, -1 on blocked cells.
    cells : ndarray of int32, shape (V, 2)
        ``(row, col)`` of each vertex.
    nbr : ndarray of int32, shape (V, 4)
        4-neighbours of each vertex (up, down, left, right order), padded with -1.
    deg : ndarray of int32, shape (V,)
        Number of neighbours.
    """

    index: NDArray[np.int32]
    cells: NDArray[np.int32]
    nbr: NDArray[np.int32]
    deg: NDArray[np.int32]

    @property
    def n_vertices(self) -> int:
        return int(self.cells.shape[0])

    @classmethod
    def from_grid(cls, grid: NDArray[np.bool_]) -> Graph:
        h, w = grid.shape
        free = ~grid
        index = np.full((h, w), -1, dtype=np.int32)
        rows, cols = np.nonzero(free)
        index[rows, cols] = np.arange(rows.size, dtype=np.int32)
        cells = np.stack([rows, cols], axis=1).astype(np.int32)
        nbr = np.full((rows.size, 4), -1, dtype=np.int32)
        for k, (dr, dc) in enumerate(MOVES):
            r, c = rows + dr, cols + dc
            ok = (r >= 0) & (r < h) & (c >= 0) & (c < w)
            ok[ok] = free[r[ok], c[ok]]
            nbr[ok, k] = index[r[ok], c[ok]]
        # pack the valid neighbours to the front, keeping the move order
        order = np.argsort(nbr < 0, axis=1, kind="stable")
        nbr = np.take_along_axis(nbr, order, axis=1)
        deg = (nbr >= 0).sum(axis=1).astype(np.int32)
        return cls(index, cells, np.ascontiguousarray(nbr), deg)


@dataclass(frozen=True, eq=False)
class Problem:
    """A checked MAPF instance, as the solvers receive it.

    Attributes
    ----------
    grid : ndarray of bool, shape (H, W)
        True = blocked.
    starts, goals : ndarray of int64, shape (N, 2)
        Cells ``(row, col)``.
    graph : Graph
    start_v, goal_v : ndarray of int32, shape (N,)
        Vertex ids of the starts and goals.
    dist : ndarray of int32, shape (N, V)
        ``dist[i, v]``: moves from ``v`` to agent ``i``'s goal (-1: unreachable), or a
        lower bound of it with ``heuristic="landmarks"`` (0 exactly on the goal).
    heuristic : str
        ``"exact"`` or ``"landmarks"`` (see :mod:`planners.mapf.heuristics`).
    """

    grid: NDArray[np.bool_]
    starts: NDArray[np.int64]
    goals: NDArray[np.int64]
    graph: Graph
    start_v: NDArray[np.int32]
    goal_v: NDArray[np.int32]
    dist: NDArray[np.int32]
    heuristic: str = "exact"

    @property
    def n_agents(self) -> int:
        return int(self.starts.shape[0])

    @property
    def lower_bound(self) -> int:
        """Sum over agents of their own shortest distance (a lower bound of the sum of
        costs); with ``heuristic="landmarks"`` the sum of the bounds, a weaker one."""
        return int(self.dist[np.arange(self.n_agents), self.start_v].sum())


def _check_grid(grid: Any) -> NDArray[np.bool_]:
    g = np.asarray(grid)
    if g.ndim != 2 or g.shape[0] < 1 or g.shape[1] < 1:
        raise MAPFInputError(f"grid must be a non-empty 2-D array, got shape {g.shape}")
    if g.dtype != np.bool_:
        if not np.issubdtype(g.dtype, np.integer) or not np.isin(g, (0, 1)).all():
            raise MAPFInputError(
                f"grid must be a bool array (True = blocked), got dtype {g.dtype}"
            )
        g = g.astype(bool)
    return np.ascontiguousarray(g)


def check_cells(name: str, cells: ArrayLike, shape: tuple[int, int]) -> NDArray[np.int64]:
    """``cells`` as an (N, 2) int64 array of in-bounds ``(row, col)``, or a clear error."""
    a = np.asarray(cells)
    if a.ndim != 2 or a.shape[1] != 2:
        raise MAPFInputError(f"{name} must have shape (N, 2) of (row, col), got {a.shape}")
    if a.shape[0] < 1:
        raise MAPFInputError(f"{name} is empty: need at least one agent")
    if not np.issubdtype(a.dtype, np.integer):
        if not np.issubdtype(a.dtype, np.floating) or not np.all(a == np.round(a)):
            raise MAPFInputError(f"{name} must hold integer cells, got dtype {a.dtype}")
    a = a.astype(np.int64)
    h, w = shape
    out = (a[:, 0] < 0) | (a[:, 0] >= h) | (a[:, 1] < 0) | (a[:, 1] >= w)
    if out.any():
        i = int(np.argmax(out))
        raise MAPFInputError(
            f"{name}[{i}] = {tuple(a[i].tolist())} is outside the {h} x {w} grid"
        )
    return a


def _check_free_distinct(name: str, a: NDArray[np.int64], grid: NDArray[np.bool_]) -> None:
    blocked = grid[a[:, 0], a[:, 1]]
    if blocked.any():
        i = int(np.argmax(blocked))
        raise MAPFInputError(f"{name}[{i}] = {tuple(a[i].tolist())} is a blocked cell")
    _, first, counts = np.unique(a, axis=0, return_index=True, return_counts=True)
    if (counts > 1).any():
        cell = a[first[np.argmax(counts > 1)]]
        same = np.nonzero((a == cell).all(axis=1))[0].tolist()
        raise MAPFInputError(
            f"{name} are not distinct: agents {same} share the cell {tuple(cell.tolist())}"
        )


# One grid's distance rows, reused across calls (the benchmark solves many instances
# on one map): goal vertex -> row. Bounded, so a long session does not grow without end.
_CACHE: dict[str, Any] = {"key": None, "rows": {}}
_CACHE_ROWS = 4096


def clear_cache() -> None:
    """Forget the cached exact distance rows (to time building them from scratch)."""
    _CACHE["key"] = None
    _CACHE["rows"] = {}


def _grid_key(grid: NDArray[np.bool_]) -> str:
    return f"{grid.shape}:" + hashlib.sha1(np.packbits(grid).tobytes()).hexdigest()


def distance_rows(graph: Graph, grid: NDArray[np.bool_], goal_v: NDArray[np.int32]
                  ) -> NDArray[np.int32]:
    """``(len(goal_v), V)`` BFS tables, one compiled BFS per distinct goal not cached."""
    key = _grid_key(grid)
    if _CACHE["key"] != key:
        _CACHE["key"] = key
        _CACHE["rows"] = {}
    rows: dict[int, NDArray[np.int32]] = _CACHE["rows"]
    missing = np.array(sorted({int(g) for g in goal_v} - rows.keys()), dtype=np.int32)
    if missing.size:
        fresh = np.empty((missing.size, graph.n_vertices), dtype=np.int32)
        bfs_tables(graph.nbr, graph.deg, missing, fresh)
        if len(rows) + missing.size > _CACHE_ROWS:
            rows.clear()
        for k, g in enumerate(missing.tolist()):
            rows[g] = fresh[k]
    return np.stack([rows[int(g)] for g in goal_v])


def check_instance(
    grid: ArrayLike, starts: ArrayLike, goals: ArrayLike
) -> tuple[NDArray[np.bool_], NDArray[np.int64], NDArray[np.int64]]:
    """The grid, starts and goals as arrays, checked for form: a bool grid, (N, 2) cells
    inside it, as many starts as goals. Raises MAPFInputError."""
    g = _check_grid(grid)
    s = check_cells("starts", starts, g.shape)
    t = check_cells("goals", goals, g.shape)
    if s.shape != t.shape:
        raise MAPFInputError(
            f"starts and goals must have the same shape, got {s.shape} and {t.shape}"
        )
    return g, s, t


def make_problem(grid: ArrayLike, starts: ArrayLike, goals: ArrayLike, *,
                 heuristic: str = "exact") -> Problem:
    """Check an instance and build its graph and distance tables (``heuristic``:
    ``"exact"`` BFS per goal, or ``"landmarks"`` ALT bounds from five BFS).

    Raises
    ------
    MAPFInputError
        A malformed grid, mismatched or malformed starts and goals, a start or goal on a
        blocked cell or outside the grid, two agents sharing a start or a goal, or a goal
        that cannot be reached from its start, an unknown heuristic.
    """
    if heuristic != "exact" and heuristic not in HEURISTICS:
        raise MAPFInputError(f"unknown heuristic {heuristic!r}; known: exact, "
                             f"{', '.join(sorted(HEURISTICS))}")
    g, s, t = check_instance(grid, starts, goals)
    _check_free_distinct("starts", s, g)
    _check_free_distinct("goals", t, g)
    graph = Graph.from_grid(g)
    start_v = graph.index[s[:, 0], s[:, 1]]
    goal_v = graph.index[t[:, 0], t[:, 1]]
    dist = (distance_rows(graph, g, goal_v) if heuristic == "exact"
            else HEURISTICS[heuristic](graph, g, goal_v))
    d0 = dist[np.arange(s.shape[0]), start_v]
    if (d0 < 0).any():
        i = int(np.argmax(d0 < 0))
        raise MAPFInputError(
            f"agent {i}: goal {tuple(t[i].tolist())} cannot be reached from its start "
            f"{tuple(s[i].tolist())}"
        )
    return Problem(g, s, t, graph, start_v, goal_v, dist, heuristic)
