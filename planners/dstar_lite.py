"""D* Lite (Koenig & Likhachev, 2002): the incremental baseline for replanning.

Same graph and cost model as the other planners. The search runs from the goal, so when
cells change or the robot moves only the affected part of the search is repaired.
"""

from __future__ import annotations

import time

import numpy as np
from numpy.typing import NDArray

from . import _core
from ._core import Cell, Frame
from ._editing import EditableMap
from ._kernels.dstar import apply_changes, compute_shortest_path, extract_path, requeue
from ._kernels.search import octile
from .cost_model import CostModel
from .costmap import Costmap
from .errors import NoPathError
from .registry import PlannerSpec, register_planner
from .result import PlanResult

__all__ = ["DStarLite"]


class DStarLite(EditableMap):
    """An incremental planner that keeps its search between queries.

    Parameters
    ----------
    costmap : Costmap
        The initial map.
    start, goal : pair of int or float
        ``(row, col)`` cells, or ``(x, y)`` [m] with ``frame="world"``.
    cost_model : CostModel or {"thesis", "uniform"}, optional
        Default ``CostModel.thesis()``.
    frame : {"cell", "world"}
        How cells are given to the constructor, :meth:`move_start` and :meth:`update_cells`.
    smoothing_threshold : float
        theta of the line-of-sight smoothing that makes ``waypoints``.

    Examples
    --------
    >>> import numpy as np
    >>> from planners import Costmap
    >>> cm = Costmap.from_occupancy(np.zeros((20, 20), bool), inflation=None)
    >>> d = DStarLite(cm, (10, 0), (10, 19), cost_model="uniform")
    >>> d.plan().cost
    19.0
    >>> d.update_cells([(r, 10) for r in range(3, 17)], 254)
    >>> round(d.plan().cost, 4)
    24.799
    """

    def __init__(
        self,
        costmap: Costmap,
        start: Cell,
        goal: Cell,
        *,
        cost_model: CostModel | str | None = None,
        frame: Frame = "cell",
        smoothing_threshold: float = 0.0,
    ) -> None:
        q = _core.prepare(
            costmap,
            start,
            goal,
            cost_model=cost_model,
            frame=frame,
            smoothing_threshold=smoothing_threshold,
            check_connected=False,
        )  # the map may change; plan() says "no path"
        self._init_map(q.costmap, q.model, frame)
        self._smoothing = q.smoothing_threshold
        n = self._graph.n
        self._g = np.full(n, np.inf)
        self._rhs = np.full(n, np.inf)
        self._key1 = np.zeros(n)
        self._key2 = np.zeros(n)
        self._open = np.zeros(n, np.uint8)
        self._state = np.zeros(2, np.int64)
        self.start = q.start
        self.goal = q.goal
        self._last = q.start
        self._km = 0.0
        self._rhs[self.goal] = 0.0
        self._open[self.goal] = 1
        self._requeue(1024)

    def _search(self) -> tuple:
        """The search state arrays, in the kernels' order (after ``km``)."""
        return (
            self._g,
            self._rhs,
            self._key1,
            self._key2,
            self._open,
            self._hk1,
            self._hk2,
            self._hv,
            self._state,
        )

    def _requeue(self, capacity: int) -> None:
        """A fresh heap of ``capacity`` holding every open cell with its current key."""
        idx = np.flatnonzero(self._open)
        capacity = max(capacity, 2 * len(idx) + 16)
        self._hk1, self._hk2 = np.empty(capacity), np.empty(capacity)
        self._hv = np.empty(capacity, np.int64)
        self._open[:] = 0
        self._state[0] = 0
        requeue(idx, *self._search(), self.start, self._graph.width, self._km)

    def plan(self) -> PlanResult:
        """Repair the search and return the path from the current start to the goal.

        ``expansions`` counts the cells expanded by this repair only.

        Raises
        ------
        NoPathError
            The goal is unreachable from the current start, or an update made the start or
            the goal cell impassable (the search is kept; move the start or wait).
        """
        t0 = time.perf_counter()
        before = int(self._state[1])
        g, m = self._graph, self.model
        for name, cell in (("start", self.start), ("goal", self.goal)):
            if not g.passable_flat[cell]:
                raise NoPathError(f"the {name} cell {divmod(cell, g.width)} is impassable now")
        while not compute_shortest_path(
            g.cval,
            g.nbr,
            g.offsets,
            g.steps,
            g.width,
            m.alpha,
            m.beta,
            self.start,
            self.goal,
            self._km,
            *self._search(),
        ):
            self._requeue(2 * len(self._hk1))
        expansions = int(self._state[1]) - before
        flat = extract_path(
            g.cval,
            g.nbr,
            g.offsets,
            g.steps,
            m.alpha,
            m.beta,
            self.start,
            self.goal,
            self._g,
            g.n + 1,
        )
        if len(flat) == 0:
            raise NoPathError(
                f"goal {divmod(self.goal, g.width)} is unreachable from "
                f"{divmod(self.start, g.width)}"
            )
        q = _core.Query(self._view, m, g, self.start, self.goal, 0.0, self._smoothing, False)
        return _core.finish(q, "dstar_lite", _core.extract_flat(q, flat), expansions, t0, 0.0,
                            None)

    def move_start(self, start: Cell) -> None:
        """The robot moved: plan from ``start`` next time (keeps the search)."""
        s = _core.cell_index("start", start, self._view, self._graph, self._frame)
        self._km += octile(self._last, s, self._graph.width)
        self._last = s
        self.start = s

    def _apply(
        self,
        flat: NDArray[np.int64],
        values: NDArray[np.uint8],
        cval: NDArray[np.float64],
        ok: NDArray[np.bool_],
    ) -> None:
        g, m = self._graph, self.model
        h, w = g.shape
        while not apply_changes(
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
            m.alpha,
            m.beta,
            m.corner_cutting,
            self.start,
            self.goal,
            self._km,
            *self._search(),
        ):
            self._requeue(2 * len(self._hk1))


def dstar_lite(
    costmap: Costmap,
    start: Cell,
    goal: Cell,
    *,
    cost_model: CostModel | str | None = None,
    frame: Frame = "cell",
    smoothing_threshold: float = 0.0,
) -> PlanResult:
    """One D* Lite plan (``DStarLite(...).plan()``); the search is worth keeping only over
    a changing map, where :class:`DStarLite` itself repairs it.

    Examples
    --------
    >>> import numpy as np
    >>> from planners import Costmap
    >>> cm = Costmap.from_occupancy(np.zeros((20, 20), bool), inflation=None)
    >>> dstar_lite(cm, (10, 0), (10, 19), cost_model="uniform").cost
    19.0
    """
    return DStarLite(costmap, start, goal, cost_model=cost_model, frame=frame,
                     smoothing_threshold=smoothing_threshold).plan()


register_planner(PlannerSpec("dstar_lite", dstar_lite, incremental=DStarLite, label="D* Lite"),
                 replace=True)
