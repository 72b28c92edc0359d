"""Compiled building blocks of the planners that other packages' kernels may call (numba
functions; call them from ``@njit`` code): the octile distance and the landmark bound of
MLB A*'s heuristic, and the cost model's edge weight. The rest of ``planners._kernels``
stays private."""

from __future__ import annotations

from ._kernels.search import edge_weight, landmark_bound, octile

__all__ = ["edge_weight", "landmark_bound", "octile"]
