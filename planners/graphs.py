"""The search graph as whole tables: our Dijkstra's cost field, and a scipy CSR matrix."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from . import _core, _graph
from ._core import Cell, Frame
from .cost_model import CostModel
from .costmap import Costmap

__all__ = ["distance_field", "to_csgraph"]


def distance_field(
    costmap: Costmap,
    source: Cell,
    *,
    cost_model: CostModel | str | None = None,
    frame: Frame = "cell",
) -> NDArray[np.float64]:
    """Cost from ``source`` to every cell (our Dijkstra filling a whole table); inf where
    unreachable, shape (H, W).

    Examples
    --------
    >>> import numpy as np
    >>> from planners import Costmap
    >>> cm = Costmap.from_occupancy(np.zeros((3, 3), bool))
    >>> distance_field(cm, (0, 0), cost_model="uniform")[2, 2].round(4)
    np.float64(2.8284)
    """
    cm = _core.as_costmap(costmap)
    model = _core.as_model(cost_model)
    graph = _graph.graph_for(cm, model)
    s = _core.cell_index("source", source, cm, graph, frame)
    return _graph.cost_field(graph, np.array([s], np.int64)).reshape(graph.shape)


def to_csgraph(costmap: Costmap, cost_model: CostModel | str | None = None) -> Any:
    """The graph as a ``scipy.sparse.csr_matrix`` (N x N, N = H * W) for scipy's csgraph.

    Examples
    --------
    >>> import numpy as np
    >>> from planners import Costmap
    >>> to_csgraph(Costmap.from_occupancy(np.zeros((2, 2), bool))).nnz
    12
    """
    from scipy.sparse import csr_matrix

    cm = _core.as_costmap(costmap)
    model = _core.as_model(cost_model)
    graph = _graph.graph_for(cm, model)
    rows, cols, data = [], [], []
    idx = np.arange(graph.n)
    for d in range(8):
        u = idx[(graph.nbr >> d) & 1 == 1]
        v = u + graph.offsets[d]
        cu, cv = graph.cval[u], graph.cval[v]
        w = graph.steps[d] * (1 + model.alpha * (cu + cv) / 2 + model.beta * np.abs(cu - cv))
        data.append(w)
        rows.append(u)
        cols.append(v)
    coo = (np.concatenate(data), (np.concatenate(rows), np.concatenate(cols)))
    return csr_matrix(coo, shape=(graph.n, graph.n))
