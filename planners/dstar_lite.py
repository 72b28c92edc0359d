"""D* Lite (Koenig & Likhachev, 2002): the incremental baseline for replanning.

Same graph and cost model as the other planners. The search runs from the goal, so when
cells change or the robot moves only the affected part of the search is repaired.
"""

from __future__ import annotations

import time

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _core
from ._core import Cell, Frame
from ._graph import GridGraph
from ._kernels.dstar import apply_changes, compute_shortest_path, extract_path, requeue
from ._kernels.search import octile
from .cost_model import CostModel
from .costmap import Costmap
from .errors import CostmapError, InvalidCellError, NoPathError
from .result import PlanResult

__all__ = ["DStarLite"]


class DStarLite:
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
            check_connected=False,  # the map may change; plan() says when there is no path
        )
        base: GridGraph = q.graph
        self.model = q.model
        self._frame = frame
        self._smoothing = q.smoothing_threshold
        self._resolution, self._origin = q.costmap.resolution, q.costmap.origin
        self._map: Costmap | None = q.costmap
        self._costs = np.array(q.costmap.costs)  # our own, mutable copy
        self._arrays = _Arrays(
            base.shape, base.cval.copy(), base.passable_flat.copy(), base.nbr.copy()
        )
        n = base.n
        self._offsets, self._steps = base.offsets, base.steps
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

    def _requeue(self, capacity: int) -> None:
        """A fresh heap of ``capacity`` holding every open cell with its current key."""
        idx = np.flatnonzero(self._open)
        capacity = max(capacity, 2 * len(idx) + 16)
        self._hk1, self._hk2 = np.empty(capacity), np.empty(capacity)
        self._hv = np.empty(capacity, np.int64)
        self._open[:] = 0
        self._state[0] = 0
        a = self._arrays
        requeue(
            idx,
            self._g,
            self._rhs,
            self._key1,
            self._key2,
            self._open,
            self._hk1,
            self._hk2,
            self._hv,
            self._state,
            self.start,
            a.width,
            self._km,
        )

    def _compute(self) -> None:
        a = self._arrays
        while not compute_shortest_path(
            a.cval,
            a.nbr,
            self._offsets,
            self._steps,
            a.width,
            self.model.alpha,
            self.model.beta,
            self.start,
            self.goal,
            self._km,
            self._g,
            self._rhs,
            self._key1,
            self._key2,
            self._open,
            self._hk1,
            self._hk2,
            self._hv,
            self._state,
        ):
            self._requeue(2 * len(self._hk1))

    @property
    def costmap(self) -> Costmap:
        """The map as it is now (after all updates)."""
        if self._map is None:
            self._map = Costmap(
                self._costs.copy(), resolution=self._resolution, origin=self._origin
            )
        return self._map

    def plan(self) -> PlanResult:
        """Repair the search and return the path from the current start to the goal.

        ``expansions`` counts the cells expanded by this repair only.

        Raises
        ------
        NoPathError
            The goal is unreachable from the current start.
        """
        t0 = time.perf_counter()
        before = int(self._state[1])
        self._compute()
        expansions = int(self._state[1]) - before
        a = self._arrays
        flat = extract_path(
            a.cval,
            a.nbr,
            self._offsets,
            self._steps,
            self.model.alpha,
            self.model.beta,
            self.start,
            self.goal,
            self._g,
            len(self._g) + 1,
        )
        if len(flat) == 0:
            raise NoPathError(
                f"goal {divmod(self.goal, a.width)} is unreachable from "
                f"{divmod(self.start, a.width)}"
            )
        q = _core.Query(
            self.costmap,
            self.model,
            a,
            self.start,
            self.goal,
            0.0,  # type: ignore[arg-type]
            self._smoothing,
            False,
        )
        return _core.finish(q, "dstar_lite", flat, expansions, t0, 0.0, None)

    def move_start(self, start: Cell) -> None:
        """The robot moved: plan from ``start`` next time (keeps the search)."""
        s = _core.cell_index("start", start, self.costmap, self._arrays, self._frame)  # type: ignore[arg-type]
        self._km += octile(self._last, s, self._arrays.width)
        self._last = s
        self.start = s

    def update_cells(self, cells: ArrayLike, costs: ArrayLike) -> None:
        """Set the uint8 cost of each cell in ``cells`` ((row, col), or (x, y) [m] with
        ``frame="world"``) to ``costs`` (one value, or one per cell)."""
        c = np.asarray(cells)
        if c.ndim == 1:
            c = c.reshape(1, -1)
        if c.ndim != 2 or c.shape[1] != 2:
            raise CostmapError(f"cells must be (N, 2), got shape {c.shape}")
        if self._frame == "world":
            c = self.costmap.world_to_cell(c.astype(np.float64))
        c = c.astype(np.int64)
        h, w = self._arrays.shape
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
        """Replace the map by ``costmap`` (same shape); only the changed cells are repaired."""
        if not isinstance(costmap, Costmap) or costmap.shape != self._arrays.shape:
            raise CostmapError(f"update needs a Costmap of shape {self._arrays.shape}")
        new = costmap.costs.ravel()
        flat = np.flatnonzero(new != self._costs.ravel())
        self._apply(flat, new[flat])

    def _apply(self, flat: NDArray[np.int64], values: NDArray[np.uint8]) -> None:
        if len(flat) == 0:
            return
        probe = Costmap(values.reshape(1, -1))
        ok = self.model.passable(probe).ravel()
        cv = self.model.cell_values(probe).ravel()
        a = self._arrays
        for name, cell in (("start", self.start), ("goal", self.goal)):
            hit = flat == cell
            if hit.any() and not ok[hit].all():
                raise InvalidCellError(
                    f"the update makes the {name} cell {divmod(cell, a.width)} impassable"
                )
        self._costs.ravel()[flat] = values
        self._map = None
        h, w = a.shape
        while not apply_changes(
            flat,
            cv,
            ok,
            a.cval,
            a.passable_flat,
            a.nbr,
            self._offsets,
            self._steps,
            h,
            w,
            self.model.alpha,
            self.model.beta,
            self.model.corner_cutting,
            self.start,
            self.goal,
            self._km,
            self._g,
            self._rhs,
            self._key1,
            self._key2,
            self._open,
            self._hk1,
            self._hk2,
            self._hv,
            self._state,
        ):
            self._requeue(2 * len(self._hk1))


class _Arrays:
    """The mutable graph arrays of a D* Lite search (what ``_core`` reads of a graph)."""

    def __init__(
        self,
        shape: tuple[int, int],
        cval: NDArray[np.float64],
        passable_flat: NDArray[np.bool_],
        nbr: NDArray[np.uint8],
    ) -> None:
        self.shape = shape
        self.width = shape[1]
        self.cval = cval
        self.passable_flat = passable_flat
        self.passable = passable_flat.reshape(shape)
        self.nbr = nbr
