"""Line-of-sight path smoothing (the thesis's pass)."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _core, _graph
from .cost_model import CostModel
from .costmap import Costmap
from .errors import CostmapError

__all__ = ["smooth_path"]


def smooth_path(
    costmap: Costmap,
    path: ArrayLike,
    *,
    threshold: float = 0.0,
    cost_model: CostModel | None = None,
) -> NDArray[np.int64]:
    """Drop the middle point B of A, B, C while the straight line A-C has line of sight.

    Line of sight (a Bresenham line from A to C): every cell passable under the cost model,
    the highest cost <= ``threshold`` and the mean cost <= ``threshold / 2``; without
    corner cutting a diagonal step also needs both cells beside it passable. The result
    never crosses an impassable cell and is never longer than ``path``.

    Parameters
    ----------
    costmap : Costmap
    path : array_like of int, shape (N, 2)
        Cells ``(row, col)``, typically a planner's path.
    threshold : float
        theta, the highest cell cost a shortcut may cross (default 0: free cells only).
    cost_model : CostModel, optional
        Decides passability and corner cutting. Default ``CostModel.thesis()``.

    Returns
    -------
    ndarray of int64, shape (M, 2)
        The kept cells, first and last included.

    Examples
    --------
    >>> import numpy as np
    >>> from planners import Costmap
    >>> cm = Costmap.from_occupancy(np.zeros((5, 5), bool))
    >>> smooth_path(cm, [(0, 0), (1, 1), (2, 2), (2, 3)]).tolist()
    [[0, 0], [2, 3]]
    """
    model = cost_model if cost_model is not None else CostModel.thesis()
    p = np.asarray(path)
    if p.ndim != 2 or p.shape[1] != 2 or not np.issubdtype(p.dtype, np.integer):
        raise CostmapError(
            f"path must be an (N, 2) array of integer cells, got {p.shape} {p.dtype}"
        )
    if not math.isfinite(threshold) or threshold < 0:
        raise CostmapError(f"threshold must be finite and >= 0, got {threshold!r}")
    h, w = costmap.shape
    if len(p) and ((p < 0).any() or (p[:, 0] >= h).any() or (p[:, 1] >= w).any()):
        raise CostmapError(f"path has cells outside the {h} x {w} grid")
    graph = _graph.graph_for(costmap, model)
    p = np.ascontiguousarray(p, dtype=np.int64)
    return p[_core.smooth_cells(graph, p, float(threshold))]
