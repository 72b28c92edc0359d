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
from numpy.typing import NDArray

from . import _core
from ._core import Cell, Frame
from ._editing import EditableMap
from ._kernels.edits import edit_and_count_cheaper
from ._kernels.search import MODE_LANDMARKS, MODE_NONE, MODE_OCTILE
from .cost_model import CostModel
from .costmap import Costmap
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


class Replanner(EditableMap):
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
        self._init_map(cm, _core.as_model(cost_model))
        if landmarks is not None:
            landmarks.check(cm, self.model)
        self._landmarks = landmarks
        self._stale = False
        self.rebuilds = 0

    @property
    def tables_stale(self) -> bool:
        """True when an edit made a move cheaper since the tables were built."""
        return self._stale

    def _apply(
        self,
        flat: NDArray[np.int64],
        values: NDArray[np.uint8],
        cval: NDArray[np.float64],
        ok: NDArray[np.bool_],
    ) -> None:
        g = self._graph
        h, w = g.shape
        cheaper = edit_and_count_cheaper(
            flat,
            cval,
            ok,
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
            self._view,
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
