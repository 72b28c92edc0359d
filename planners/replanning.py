"""Replanning on a changing map with MLB A*'s landmark tables kept.

A :class:`Replanner` owns a mutable copy of a costmap's graph. Edits patch the graph in
place (only the 3 x 3 block around each changed cell), so a replan costs one search.

Landmark tables hold exact costs of the map they were built on. While no move gets
cheaper, those costs stay lower bounds of the new costs and the heuristic stays
admissible and consistent: the tables are kept. When an edit makes any move cheaper (a
cell's cost falls, a cell opens up, or, under the thesis's model, a cost rises to meet
its neighbour's and shrinks the ``beta |C[u] - C[v]|`` term), the tables could
overestimate: they are rebuilt before the next MLB A* query (``preprocessing_seconds`` of
that result says how long it took). Nothing is approximated.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _core
from ._core import Cell, Frame
from ._kernels.edits import edit_and_count_cheaper
from ._kernels.search import MODE_LANDMARKS, MODE_NONE, MODE_OCTILE
from .cost_model import CostModel
from .costmap import Costmap
from .errors import CostmapError, InvalidCellError
from .landmarks import Landmarks
from .planning import DEFAULT_LANDMARKS, DEFAULT_STRATEGY
from .result import PlanResult

__all__ = ["Replanner"]

_KINDS = {
    "mlb_astar": MODE_LANDMARKS,
    "astar": MODE_OCTILE,
    "bidirectional_astar": MODE_OCTILE,
    "dijkstra": MODE_NONE,
}


class Replanner:
    """Plans again and again on one map while its cells change.

    Parameters
    ----------
    costmap : Costmap
        The map as it is first.
    cost_model : CostModel or {"thesis", "uniform"}, optional
        Default ``CostModel.thesis()``.
    landmarks : Landmarks, optional
        Tables for ``costmap`` (default: 16 landmarks by angle sectors, built on the first
        MLB A* query).

    Attributes
    ----------
    rebuilds : int
        How many times the tables were rebuilt because a move got cheaper.

    Examples
    --------
    >>> import numpy as np
    >>> from planners import Costmap
    >>> cm = Costmap.from_occupancy(np.zeros((40, 60), bool), inflation=None)
    >>> rp = Replanner(cm, cost_model="uniform")
    >>> rp.plan((20, 0), (20, 59)).cost
    59.0
    >>> rp.update_cells([(r, 30) for r in range(5, 35)], 254)   # a wall appears: kept tables
    >>> round(rp.plan((20, 0), (20, 59)).cost, 4), rp.tables_stale
    (71.4264, False)
    """

    def __init__(
        self,
        costmap: Costmap,
        *,
        cost_model: CostModel | str | None = None,
        landmarks: Landmarks | None = None,
    ) -> None:
        cm = _core.as_costmap(costmap)
        self.model = _core.as_model(cost_model)
        base = _core.graph_of(cm, self.model)
        self._resolution, self._origin = cm.resolution, cm.origin
        self._costs = np.array(cm.costs)
        self._graph = base.mutable_copy()
        if landmarks is not None:
            landmarks.check(cm, self.model)
        self._landmarks = landmarks
        self._stale = False
        self.rebuilds = 0
        self._map: Costmap | None = cm

    @property
    def costmap(self) -> Costmap:
        """The map as it is now."""
        if self._map is None:
            self._map = Costmap(
                self._costs.copy(), resolution=self._resolution, origin=self._origin
            )
        return self._map

    @property
    def tables_stale(self) -> bool:
        """True when an edit made a move cheaper since the tables were built."""
        return self._stale

    def update_cells(self, cells: ArrayLike, costs: ArrayLike, *, frame: Frame = "cell") -> None:
        """Set the uint8 cost of ``cells`` ((row, col), or (x, y) [m] with ``frame="world"``)
        to ``costs`` (one value, or one per cell)."""
        c = np.asarray(cells)
        if c.ndim == 1:
            c = c.reshape(1, -1)
        if c.ndim != 2 or c.shape[1] != 2:
            raise CostmapError(f"cells must be (N, 2), got shape {c.shape}")
        if frame == "world":
            c = self.costmap.world_to_cell(c.astype(np.float64))
        c = c.astype(np.int64)
        h, w = self._graph.shape
        bad = (c[:, 0] < 0) | (c[:, 0] >= h) | (c[:, 1] < 0) | (c[:, 1] >= w)
        if bad.any():
            raise InvalidCellError(
                f"cell {tuple(c[bad][0].tolist())} is outside the {h} x {w} grid"
            )
        v = np.broadcast_to(np.asarray(costs), (len(c),))
        if not np.issubdtype(v.dtype, np.integer) or (v < 0).any() or (v > 255).any():
            raise CostmapError("costs must be integers in 0..255 (uint8)")
        self._apply(c[:, 0] * w + c[:, 1], v.astype(np.uint8))

    def update(self, costmap: Costmap) -> None:
        """Replace the map by ``costmap`` (same shape); only the changed cells are patched."""
        if not isinstance(costmap, Costmap) or costmap.shape != self._graph.shape:
            raise CostmapError(f"update needs a Costmap of shape {self._graph.shape}")
        new = costmap.costs.ravel()
        flat = np.flatnonzero(new != self._costs.ravel())
        self._apply(flat, new[flat])

    def _apply(self, flat: NDArray[np.int64], values: NDArray[np.uint8]) -> None:
        if len(flat) == 0:
            return
        probe = Costmap(values.reshape(1, -1))
        g = self._graph
        h, w = g.shape
        cheaper = edit_and_count_cheaper(
            flat,
            self.model.cell_values(probe).ravel(),
            self.model.passable(probe).ravel(),
            g.cval,
            g.passable_flat,
            g.nbr,
            g.offsets,
            g.steps,
            h,
            w,
            self.model.alpha,
            self.model.beta,
            self.model.corner_cutting,
        )
        self._costs.ravel()[flat] = values
        self._map = None
        if cheaper:
            self._stale = True

    def _tables(self) -> tuple[Landmarks, float]:
        if self._landmarks is None or self._stale:
            t0 = time.perf_counter()
            self._landmarks = Landmarks.build(
                self.costmap, self.model, count=DEFAULT_LANDMARKS, strategy=DEFAULT_STRATEGY
            )
            self.rebuilds += int(self._stale)
            self._stale = False
            return self._landmarks, time.perf_counter() - t0
        return self._landmarks, 0.0

    def plan(
        self,
        start: Cell,
        goal: Cell,
        planner: str = "mlb_astar",
        *,
        frame: Frame = "cell",
        smoothing_threshold: float = 0.0,
        **options: Any,
    ) -> PlanResult:
        """Plan on the map as it is now with any of the four planners.

        Without tables kept from before, MLB A* builds them first (in
        ``preprocessing_seconds``). Options: ``heuristic_weight``, ``record_search``.
        """
        if planner not in _KINDS:
            raise ValueError(f"unknown planner {planner!r}; choose one of {sorted(_KINDS)}")
        weight = options.pop("heuristic_weight", 1.0)
        record = bool(options.pop("record_search", False))
        if options:
            raise TypeError(f"unexpected options {sorted(options)}")
        factor = 1.0 if planner == "dijkstra" else _core.weight_factor(weight)
        q = _core.prepare_on(
            self._graph,
            self._view(),
            start,
            goal,
            model=self.model,
            frame=frame,
            smoothing_threshold=smoothing_threshold,
            record_search=record,
        )
        mode = _KINDS[planner]
        if planner == "mlb_astar":
            lm, prep = self._tables()
            return _core.run(q, planner, _core.bidirectional_kind(factor), mode, factor, lm, prep)
        kind = "uni" if planner in ("astar", "dijkstra") else _core.bidirectional_kind(factor)
        return _core.run(q, planner, kind, mode, factor)

    def _view(self) -> Any:
        return _MapView(self._costs, self._resolution, self._origin)


class _MapView:
    """What the planners' core reads of a costmap, over the replanner's own arrays."""

    def __init__(
        self, costs: NDArray[np.uint8], resolution: float, origin: tuple[float, float]
    ) -> None:
        self.costs = costs
        self.resolution = resolution
        self.origin = origin
        self.shape = costs.shape

    def world_to_cell(self, xy: ArrayLike) -> NDArray[np.int64]:
        from .coords import world_to_cell

        return world_to_cell(xy, self.resolution, self.origin)
