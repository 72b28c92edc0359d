"""Distance-to-goal tables for the MAPF solvers: exact BFS per goal, or landmark bounds.

``exact`` runs one compiled BFS per distinct goal (cached per grid). ``landmarks`` runs
one BFS from each of five landmarks (the free cells nearest the four corners and the
centre, as MLB A* places them) and bounds every distance by the ALT rule
``max_L |d(L, v) - d(L, g)|``, raised to 1 off the goal so that 0 still means "on the
goal": five BFS however many goals, for lifelong settings where goals change often. It is
a consistent lower bound, so CBS stays optimal and LaCAM complete; PIBT's greedy steps
follow it and get worse where it is loose.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from ._kernels.bfs import bfs_tables

if TYPE_CHECKING:
    from .problem import Graph

__all__ = ["HEURISTICS", "landmark_rows", "landmark_vertices"]


def landmark_vertices(graph: Graph, shape: tuple[int, int]) -> NDArray[np.int32]:
    """The distinct free vertices nearest the four corners and the centre."""
    h, w = shape
    targets = np.array([(0, 0), (0, w - 1), (h - 1, 0), (h - 1, w - 1), (h // 2, w // 2)])
    cells = graph.cells.astype(np.int64)
    d2 = ((cells[None, :, :] - targets[:, None, :]) ** 2).sum(axis=2)
    return np.unique(np.argmin(d2, axis=1)).astype(np.int32)


def landmark_rows(graph: Graph, grid: NDArray[np.bool_], goal_v: NDArray[np.int32]
                  ) -> NDArray[np.int32]:
    """``(len(goal_v), V)`` ALT lower bounds of the distance to each goal (-1 where the
    vertex cannot reach the goal)."""
    from scipy.ndimage import label

    marks = landmark_vertices(graph, grid.shape)
    table = np.empty((marks.size, graph.n_vertices), np.int32)
    bfs_tables(graph.nbr, graph.deg, marks, table)
    comp, _ = label(~grid)
    comp_v = comp[graph.cells[:, 0], graph.cells[:, 1]]
    out = np.zeros((goal_v.size, graph.n_vertices), np.int32)
    for k in range(marks.size):
        d = table[k]
        dg = d[goal_v]
        term = np.abs(d[None, :] - dg[:, None])
        term[(d[None, :] < 0) | (dg[:, None] < 0)] = 0
        np.maximum(out, term, out=out)
    np.maximum(out, 1, out=out)
    out[np.arange(goal_v.size), goal_v] = 0
    out[comp_v[None, :] != comp_v[goal_v][:, None]] = -1
    return out


#: Name -> ``f(graph, grid, goal_v) -> (N, V) int32`` table (filled by problem.py).
HEURISTICS: dict[str, Callable[..., NDArray[np.int32]]] = {"landmarks": landmark_rows}
