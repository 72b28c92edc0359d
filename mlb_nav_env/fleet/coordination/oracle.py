"""Distance-to-goal rows on the coarse graph, for PIBT's greedy choices.

Goals change with every task, so rows are made on demand and cached per goal vertex:
``"bfs"`` is one compiled breadth-first search per goal (exact), ``"landmarks"`` the
ALT lower bounds of :func:`planners.mapf.heuristics.landmark_rows` (MLB A*'s landmark
rule: five BFS once, then ``max_L |d(L, v) - d(L, g)|`` per goal).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from planners.mapf._kernels.bfs import bfs_tables
from planners.mapf.heuristics import landmark_rows

from .coarse_grid import CoarseGrid

__all__ = ["ORACLES", "DistanceOracle"]

#: The oracles :class:`DistanceOracle` knows.
ORACLES = ("bfs", "landmarks")


class DistanceOracle:
    """Cached distance rows ``row(g)[v]`` = moves from vertex ``v`` to goal vertex ``g``
    (or a lower bound of it with ``"landmarks"``; 0 exactly on the goal).

    Parameters
    ----------
    grid : CoarseGrid
    kind : {"bfs", "landmarks"}
    max_rows : int
        Cached rows before the cache is cleared.
    """

    def __init__(self, grid: CoarseGrid, kind: str = "bfs", max_rows: int = 4096) -> None:
        self._grid = grid
        self._kind = kind
        self._max = max_rows
        self._rows: dict[int, NDArray[np.int32]] = {}
        self._blocked = np.ascontiguousarray(~grid.free)

    @property
    def kind(self) -> str:
        return self._kind

    def row(self, goal: int) -> NDArray[np.int32]:
        """The ``(V,)`` int32 row of goal vertex ``goal`` (shared: do not modify)."""
        r = self._rows.get(goal)
        if r is None:
            if len(self._rows) >= self._max:
                self._rows.clear()
            g = self._grid.graph
            src = np.array([goal], dtype=np.int32)
            if self._kind == "bfs":
                out = np.empty((1, g.n_vertices), dtype=np.int32)
                bfs_tables(g.nbr, g.deg, src, out)
            else:
                out = landmark_rows(g, self._blocked, src)
            r = out[0]
            self._rows[goal] = r
        return r
