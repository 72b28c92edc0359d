"""Replanning on a changing map with MLB A*'s landmark tables kept.

A :class:`Replanner` owns a mutable copy of a costmap's graph. Edits patch the graph in
place (only the 3 x 3 block around each changed cell), so a replan costs one search.

Two kinds of tables; both are judged against the graph they were built on, never against
the previous edit, so an obstacle that comes and goes again leaves them valid:

- ``"exact"``: exact costs of the map they were built on. While no move is cheaper than
  in that map (and none exists that did not), they stay lower bounds of the costs now and
  the heuristic stays admissible and consistent. Under the thesis's model a cost *rise*
  can make a move cheaper (a cost rising to meet its neighbour's shrinks the
  ``beta |C[u] - C[v]|`` term), so an obstacle moving next to an inflated band makes
  them stale.
- ``"rise_proof"``: exact costs of the map they were built on (the floor) under
  :meth:`CostModel.lower_bound`, a model whose weights only grow as costs rise. They stay
  valid while no cell costs less than in the floor or opens up where the floor was
  impassable; the price is a weaker heuristic than exact tables.

Both states are tracked exactly and incrementally by the edit kernels (a per-cell mark
and a running count). Stale tables are rebuilt before the next MLB A* query
(``preprocessing_seconds`` of that result says how long it took); the rebuilt tables'
map becomes the new reference. Nothing is approximated.

On a map whose every edit makes cells impassable or gives them back their cost in the
first map (a :class:`~planners.LocalCostmap` with the inscribed band), MLB A* also keeps
a *goal field*, the goal as one more landmark: the first plan to a goal is an exact
backward A* from it (on past the start within ``FIELD_SLACK``), whose closed cells hold
their exact cost to the goal on that map, a bound no later map can undercut while no
cell opens that was impassable then; later plans search forward with it on top of the
landmark bound, and Adaptive A*'s bounds (cost found minus g on the expanded cells)
are kept from plan to plan while no cell opens at all. There the smoothing reads the
first map's line-of-sight tables where no cell was made impassable since. Every plan
stays exact (its cost is Dijkstra's); which of equal-cost paths it finds may differ
from a search without the field.
"""

from __future__ import annotations

import time
from enum import Enum
from typing import Any

import numpy as np
from numpy.typing import NDArray

from . import _core, _graph
from ._core import _UNBOUNDED, Cell, Frame
from ._editing import EditableMap
from ._kernels.edits import edit_tracking_cheaper, edit_tracking_floor, set_cells
from ._kernels.goal_field import field_build, field_search, learn, note_opened
from ._kernels.search import STATUS_HEAP_FULL, STATUS_NO_PATH, octile, trace
from ._kernels.smoothing import TILE_SHIFT, count_made_impassable, smooth_rising
from .cost_model import CostModel
from .costmap import Costmap
from .errors import LandmarkError, NoPathError
from .landmarks import Landmarks
from .planning import REBUILT_LANDMARKS, REBUILT_STRATEGY
from .registry import Heuristic, PlannerSpec, planner_spec
from .result import PlanResult

__all__ = ["TABLES", "Replanner", "Tables"]

#: The goal field's backward search goes on past the start while its keys stay within
#: (1 + FIELD_SLACK) x the start's cost to the goal, and its expansions within
#: FIELD_BUDGET x (octile distance + 1), at least FIELD_BUDGET_FLOOR.
FIELD_SLACK = 0.25
FIELD_BUDGET = 40
FIELD_BUDGET_FLOOR = 2000
#: MLB A*'s stages the goal field stands in for (with others, NBA* first, the replanner
#: runs them as the static planner does).
_ONE_SIDED = (("uni", None),)

class Tables(str, Enum):
    """The kinds of landmark tables a :class:`Replanner` keeps (a ``str`` enum: the plain
    strings work too)."""

    EXACT = "exact"
    RISE_PROOF = "rise_proof"


#: The values of :class:`Tables`.
TABLES = tuple(t.value for t in Tables)


class Replanner(EditableMap):
    """Plans again and again on one map while its cells change.

    Parameters
    ----------
    costmap : Costmap
        The map as it is first.
    cost_model : CostModel or {"thesis", "uniform"}, optional
        Default ``CostModel.thesis()``.
    landmarks : Landmarks, optional
        Tables for ``costmap``, built under ``cost_model`` for ``tables="exact"`` and under
        ``cost_model.lower_bound()`` for ``"rise_proof"`` (default: 16 landmarks by angle
        sectors, built on the first MLB A* query).
    tables : Tables or {"exact", "rise_proof"}
        Which tables MLB A* keeps (see the module docstring). ``"exact"`` (default): exact
        costs, stale as soon as any move is cheaper than in their map. ``"rise_proof"``:
        costs under ``cost_model.lower_bound()``, stale only when a cell costs less than
        in their map or opens up; the search itself always uses ``cost_model``.

    Attributes
    ----------
    tables : Tables
        The kind of tables kept.
    rebuilds : int
        How many times stale tables were rebuilt.

    Examples
    --------
    >>> import numpy as np
    >>> from planners import Costmap
    >>> cm = Costmap.from_occupancy(np.zeros((40, 60), bool), inflation=None)
    >>> rp = Replanner(cm, cost_model="uniform")
    >>> rp.plan((20, 0), (20, 59)).cost
    59.0
    >>> wall = [(r, 30) for r in range(5, 35)]
    >>> rp.update_cells(wall, 254)   # a wall appears: kept tables
    >>> round(rp.plan((20, 0), (20, 59)).cost, 4), rp.tables_stale
    (71.4264, False)
    >>> rp.update_cells(wall, 0)     # and goes again: back to the tables' own map
    >>> rp.tables_stale, rp.rebuilds
    (False, 0)
    """

    def __init__(
        self,
        costmap: Costmap,
        *,
        cost_model: CostModel | str | None = None,
        landmarks: Landmarks | None = None,
        tables: Tables | str = Tables.EXACT,
    ) -> None:
        try:
            tables = Tables(tables)
        except ValueError:
            raise ValueError(f"unknown tables {tables!r}; choose one of {TABLES}") from None
        cm = _core.as_costmap(costmap)
        self._init_map(cm, _core.as_model(cost_model))
        self._first_map = cm
        self._sight: _RisingSight | None = None
        self.tables = tables
        self._table_model = (self.model.lower_bound() if tables is Tables.RISE_PROOF
                             else self.model)
        self._landmarks: Landmarks | None = None
        self._count = 0  # moves cheaper than in the tables' map, or cells below the floor
        self.rebuilds = 0
        # Set by an owner whose every edit makes cells impassable or gives them back their
        # cost in the tables' map (a LocalCostmap with the inscribed band): no move can
        # get cheaper or appear, so the tables never go stale and the per-move
        # bookkeeping is skipped (its count would stay 0).
        self._rises_only = False
        self._field: _GoalField | None = None
        if landmarks is not None:
            try:
                landmarks.check(cm, self._table_model)
            except LandmarkError as e:
                how = "cost_model.lower_bound()" if tables is Tables.RISE_PROOF else "cost_model"
                raise LandmarkError(
                    f"tables={tables.value!r} needs landmarks built for this costmap under "
                    f"{how}: {e}"
                ) from e
            self._keep(landmarks)

    @property
    def landmarks(self) -> Landmarks | None:
        """The kept tables (None before the first MLB A* query unless given)."""
        return self._landmarks

    @property
    def tables_stale(self) -> bool:
        """True when the kept tables no longer bound the costs now (rebuilt on the next
        MLB A* query): for ``"exact"`` a move is cheaper than in the tables' map or did not
        exist there; for ``"rise_proof"`` a cell costs less than there or opened up."""
        return self._count > 0

    def _keep(self, landmarks: Landmarks) -> None:
        """Keep ``landmarks``, built on the map as it is now: it is their reference."""
        g = self._graph
        self._landmarks = landmarks
        self._cval0 = g.cval.copy()
        if self.tables is Tables.EXACT:
            self._ref = g.nbr.copy()  # the moves of the tables' map
            self._marks = np.zeros(g.n, np.uint8)  # bit d: move d cheaper or new
        else:
            self._ref = g.passable_flat.copy()  # the floor's passable cells
            self._marks = np.zeros(g.n, np.bool_)  # the cell is below the floor
        self._count = 0

    def _apply(
        self,
        flat: NDArray[np.int64],
        values: NDArray[np.uint8],
        cval: NDArray[np.float64],
        ok: NDArray[np.bool_],
    ) -> None:
        g = self._graph
        h, w = g.shape
        edit = (flat, cval, ok, g.cval, g.passable_flat, g.nbr, h, w, self.model.corner_cutting)
        if self._sight is not None:
            self._sight.note(flat, ok, w)
        f = self._field
        if f is not None:  # the goal field is kept only while no cell opens up
            if self._rises_only:
                if (ok & ~g.passable_flat[flat]).any():  # a cell opens: unlearn
                    f.epoch += 1
                f.opened += note_opened(flat, ok, f.passable, f.opened_marks)
            else:
                self._field = None
        if self._landmarks is None or self._rises_only:  # nothing to keep valid
            set_cells(*edit)
        elif self.tables is Tables.EXACT:
            self._count += edit_tracking_cheaper(
                *edit,
                self._cval0,
                self._ref,
                self._marks,
                g.offsets,
                g.steps,
                self.model.alpha,
                self.model.beta,
            )
        else:
            self._count += edit_tracking_floor(*edit, self._cval0, self._ref, self._marks)

    def _tables(self) -> tuple[Landmarks, float]:
        if self._landmarks is None or self.tables_stale:
            t0 = time.perf_counter()
            stale = self._landmarks is not None
            lm = Landmarks.build(
                self.costmap, self._table_model, count=REBUILT_LANDMARKS, strategy=REBUILT_STRATEGY
            )
            self._keep(lm)
            self.rebuilds += int(stale)
            return lm, time.perf_counter() - t0
        return self._landmarks, 0.0

    def plan(
        self,
        start: Cell,
        goal: Cell,
        planner: str | PlannerSpec = "mlb_astar",
        *,
        frame: Frame = "cell",
        smoothing_threshold: float = 0.0,
        **options: Any,
    ) -> PlanResult:
        """Plan on the map as it is now with any planner of :data:`~planners.PLANNERS`.

        Without tables kept from before, MLB A* builds them first (in
        ``preprocessing_seconds``). Options: ``heuristic_weight``, ``record_search``.
        """
        spec = planner_spec(planner, incremental=False)
        weight = options.pop("heuristic_weight", 1.0)
        record = bool(options.pop("record_search", False))
        if options:
            raise TypeError(f"unexpected options {sorted(options)}")
        if spec.search is None:  # a user's planner: it plans on the map as it is now
            extra = {"record_search": True} if record else {}
            if weight != 1.0:
                extra["heuristic_weight"] = weight
            return spec.function(self.costmap, start, goal, cost_model=self.model, frame=frame,
                                 smoothing_threshold=smoothing_threshold, **extra)
        factor = _core.factor_of(spec, weight)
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
        if spec.needs_landmarks:
            lm, prep = self._tables()
            if (self._rises_only and spec.heuristic is Heuristic.LANDMARKS
                    and factor == _core.weight_factor(1.0)
                    and _core.MLB_STAGES == _ONE_SIDED):  # the field serves that stage
                return self._plan_with_field(q, spec.name, lm, prep)
            return _core.run_spec(q, spec, factor, lm, prep)
        return _core.run_spec(q, spec, factor)

    def _plan_with_field(self, q: _core.Query, name: str, lm: Landmarks,
                         prep: float) -> PlanResult:
        """MLB A* on a map whose edits only make cells impassable or give them back their
        cost in the tables' map (``_rises_only``), with a goal field: the goal as one more
        landmark, exact where a backward search from it closed cells.

        The first plan to a goal (or the first after a cell opened that was impassable
        when the field was made) is that backward search itself, an exact A* from the goal
        to the start; its closed set is kept. Later plans to the same goal search forward
        with the field's bound (:mod:`planners._kernels.goal_field`) on top of the
        landmark bound: on the cells a former plan closed it is the exact cost to the goal
        on the field's map, and no map since has a cheaper move, so the bound stays a
        consistent lower bound and every plan exact.
        """
        g = self._graph
        model = self.model
        gargs = (g.cval, g.nbr, g.offsets, g.steps, g.width, model.alpha, model.beta)
        table = lm.table
        s, t = q.start, q.goal
        ws = g.workspace
        searched = None
        with ws.lock:
            t0 = time.perf_counter()
            f = self._field
            if f is None or f.goal != t or f.opened:
                f = _GoalField(g.n, t, s, g.passable_flat)
                budget = max(FIELD_BUDGET_FLOOR, int(FIELD_BUDGET * (octile(s, t, g.width) + 1)))
                while True:
                    cost, f.F, expansions, status = field_build(
                        *gargs, t, s, table, table[s], FIELD_SLACK, budget, f.g, f.par,
                        f.stamp, f.h, f.closed, f.fid, ws.heap_keys[0], ws.heap_vals[0])
                    if status != STATUS_HEAP_FULL:
                        break
                    ws.grow_heaps(2 * ws.heap_capacity)
                    f.stamp.fill(0)
                    f.closed.fill(0)
                if status == STATUS_NO_PATH:
                    self._field = None
                    raise NoPathError(
                        f"goal {divmod(t, g.width)} is unreachable from {divmod(s, g.width)}")
                self._field = f
                extracted = _core.extract_flat(q, trace(f.par, s)[::-1].copy())
                if q.record_search:
                    t_rec = time.perf_counter()
                    searched = (f.stamp == f.fid).reshape(g.shape)
                    t0 += time.perf_counter() - t_rec
            else:
                factor = _core.weight_factor(1.0)
                while True:
                    qid = ws.next_qid()
                    cost, expansions, status = field_search(
                        *gargs, s, t, table, table[t], factor, f.s0, table[f.s0], f.g,
                        f.closed, f.fid, f.F, f.learned, f.learned_stamp, f.epoch, f.order,
                        ws.g[0], ws.par[0], ws.stamp[0], ws.pot, ws.closed[0], qid,
                        ws.heap_keys[0], ws.heap_vals[0], _UNBOUNDED)
                    if status != STATUS_HEAP_FULL:
                        break
                    ws.grow_heaps(2 * ws.heap_capacity)
                if status == STATUS_NO_PATH:
                    raise NoPathError(
                        f"goal {divmod(t, g.width)} is unreachable from {divmod(s, g.width)}")
                learn(f.order, expansions, ws.g[0], cost, f.learned, f.learned_stamp, f.epoch)
                extracted = _core.extract_flat(q, trace(ws.par[0], t))
                if q.record_search:
                    t_rec = time.perf_counter()
                    searched = (ws.stamp[0] == qid).reshape(g.shape)
                    t0 += time.perf_counter() - t_rec
        return _core.finish(q, name, extracted, expansions, t0, q.prep_seconds + prep,
                            searched, self._rising_smoother(q.smoothing_threshold))

    def _rising_smoother(self, threshold: float) -> Any:
        """The smoothing on a map that only rises from the first one (``_rises_only``):
        the first map's line-of-sight tables where no cell was made impassable since."""
        if self._sight is None:
            self._sight = _RisingSight(self._first_map, self.model, self._graph)
        sight = self._sight
        g = self._graph
        corner = self.model.corner_cutting

        def smoother(rc: NDArray[np.int64]) -> NDArray[np.int64]:
            return smooth_rising(rc, g.width, g.passable_flat, g.cval, threshold, corner,
                                 *sight.tables, sight.tiles)

        return smoother


class _RisingSight:
    """The first map's line-of-sight tables, and per tile the cells passable there and
    impassable now (what :func:`smooth_rising` reads)."""

    def __init__(self, first: Costmap, model: CostModel, graph: Any) -> None:
        base = _graph.graph_for(first, model)
        tables = base.sight_tables
        assert tables is not None  # an immutable graph has them
        self.tables = tables
        self.base_passable = base.passable_flat
        h, w = graph.shape
        self.marks = self.base_passable & ~graph.passable_flat
        self.tiles = np.zeros(((h >> TILE_SHIFT) + 1, (w >> TILE_SHIFT) + 1), np.int32)
        r, c = np.divmod(np.flatnonzero(self.marks), w)
        np.add.at(self.tiles, (r >> TILE_SHIFT, c >> TILE_SHIFT), 1)

    def note(self, flat: NDArray[np.int64], ok: NDArray[np.bool_], w: int) -> None:
        count_made_impassable(flat, ok, self.base_passable, self.marks, self.tiles, w)


class _GoalField:
    """The closed set of an exact backward A* from ``goal`` towards ``s0`` on the map as it
    was then (see :mod:`planners._kernels.goal_field`), and how many cells have opened
    since (the field is valid while none has)."""

    def __init__(self, n: int, goal: int, s0: int, passable: NDArray[np.bool_]) -> None:
        self.goal = goal
        self.s0 = s0
        self.g = np.empty(n)
        self.par = np.empty(n, np.int32)
        self.stamp = np.zeros(n, np.int32)
        self.h = np.empty(n)
        self.closed = np.zeros(n, np.int32)
        self.fid = 1
        self.F = np.inf
        self.passable = passable.copy()
        self.opened_marks = np.zeros(n, np.bool_)
        self.opened = 0
        # Adaptive A*'s bounds learned by the searches since a cell last opened (epoch).
        self.learned = np.empty(n)
        self.learned_stamp = np.zeros(n, np.int32)
        self.epoch = 1
        self.order = np.empty(n, np.int32)
