"""The private core every planner runs through: validation, the kernel call, the result.

Public planners (:mod:`planners.planning`) are thin wrappers over :func:`run`.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from . import _graph
from ._kernels.bidirectional import bidir_search, nba_search, thesis_search
from ._kernels.paths import extract, extract_chain
from ._kernels.search import (
    MODE_LANDMARKS,
    MODE_NONE,
    MODE_OCTILE,
    STATUS_BUDGET,
    STATUS_HEAP_FULL,
    STATUS_NO_PATH,
    octile,
    uni_search,
)
from ._kernels.smoothing import smooth
from .cost_model import CostModel
from .costmap import INSCRIBED, Costmap, cost_name
from .errors import CostmapError, InvalidCellError, NoPathError
from .landmarks import Landmarks
from .registry import Heuristic, PlannerSpec, Search
from .result import PlanResult

#: Heap keys are g + (1 + TIE_BREAK) * h: among equal f the deeper node goes first, which
#: cuts expansions several-fold on grids; the cost stays within a relative TIE_BREAK of optimal.
TIE_BREAK = 1e-10
#: MLB A* (exact) runs these stages in turn, each exact, each but the last with an expansion
#: budget of BUDGET x (octile distance + 1) + BUDGET_FLOOR ("uni": the one-sided search,
#: "nba": NBA*). Measured on the planner suite (37 map/model pairs, 16 sector tables, best
#: of 3), the one-sided search alone is the fastest: with tight bounds it expands about one cell per
#: path cell, where NBA*'s two sides cross plateaus of equal-cost paths along different
#: paths and meet late (about 1.8 per path cell); where the bounds are loose NBA* expands
#: fewer cells but each costs two bounds and two heaps. On the thesis warehouse the median
#: plan went from 1.44 to 0.62 ms and the p95 from 5.9 to 2.5 ms (load 10) against the
#: former ("nba", 5), ("uni", None); a one-sided first stage with a budget, then NBA*, had
#: worse tails than either alone.
MLB_STAGES: tuple[tuple[Literal["uni", "nba"], int | None], ...] = (("uni", None),)
BUDGET_FLOOR = 1000

Cell = Sequence[float] | NDArray[Any]
Frame = Literal["cell", "world"]
_EMPTY_TABLE = np.zeros((1, 1))
_EMPTY_ROW = np.zeros(1)
_NO_CLEAR = np.zeros((1, 1), np.int32)
_NO_ZERO = np.zeros(1, np.uint8)
_NO_CLEARANCE = np.zeros(1, np.int16)
_UNBOUNDED = 2**62
#: A found path as :func:`~planners._kernels.paths.extract` gives it: (row, col) cells
#: int64[N, 2], cost, straight moves, diagonal moves, highest cell cost.
Extracted = tuple[NDArray[np.int64], float, int, int, int]


def as_costmap(costmap: Costmap | NDArray[np.uint8]) -> Costmap:
    if isinstance(costmap, Costmap):
        return costmap
    if isinstance(costmap, np.ndarray):
        return Costmap(costmap)
    raise CostmapError(
        f"costmap must be a planners.Costmap or a 2-D uint8 array, got {type(costmap).__name__}"
    )


#: The default cost model (frozen, so one object serves every call).
_THESIS = CostModel.thesis()


def as_model(cost_model: CostModel | str | None) -> CostModel:
    if cost_model is None:
        return _THESIS
    if isinstance(cost_model, str):
        return CostModel.preset(cost_model)
    if isinstance(cost_model, CostModel):
        return cost_model
    raise CostmapError(
        f"cost_model must be a CostModel or 'thesis'/'uniform', got {type(cost_model).__name__}"
    )


def describe(cost: int) -> str:
    """``cost 254, lethal``; a passable cost is just ``cost N``."""
    return f"cost {cost}, {cost_name(cost)}" if cost >= INSCRIBED else f"cost {cost}"


def cell_index(
    name: str, value: Cell, costmap: Costmap, graph: _graph.GridGraph, frame: Frame
) -> int:
    """Validate a start or goal and return its flat index."""
    if frame == "cell" and type(value) is tuple and len(value) == 2:
        r, c = value
        if type(r) is int and type(c) is int:  # the common case, without numpy
            h, w = graph.shape
            if 0 <= r < h and 0 <= c < w and graph.passable_flat[r * w + c]:
                return r * w + c
    a = np.asarray(value)
    if a.shape != (2,) or a.dtype == np.bool_ or not (
        np.issubdtype(a.dtype, np.integer) or np.issubdtype(a.dtype, np.floating)
    ):  # complex and text refused too
        raise InvalidCellError(f"{name} must be a pair of real numbers, got {value!r}")
    if frame == "world":
        if not np.all(np.isfinite(a)):
            raise InvalidCellError(f"{name} {tuple(a.tolist())} m is not finite")
        r, c = (int(v) for v in costmap.world_to_cell(a.astype(np.float64)))
        where = f"{name} (x={float(a[0]):g} m, y={float(a[1]):g} m) -> cell ({r}, {c})"
    elif frame == "cell":
        if not np.issubdtype(a.dtype, np.integer):
            if not np.all(np.isfinite(a)) or not np.all(a == np.round(a)):
                raise InvalidCellError(
                    f"{name} {tuple(a.tolist())} must be integer (row, col); "
                    "pass frame='world' for (x, y) in metres"
                )
        r, c = int(a[0]), int(a[1])
        where = f"{name} cell ({r}, {c})"
    else:
        raise InvalidCellError(f"frame must be 'cell' or 'world', got {frame!r}")
    h, w = costmap.shape
    if not (0 <= r < h and 0 <= c < w):
        raise InvalidCellError(f"{where} is outside the {h} x {w} grid")
    if not graph.passable[r, c]:
        raise InvalidCellError(
            f"{where} is on an impassable cell ({describe(int(costmap.costs[r, c]))})"
        )
    return r * w + c


#: Largest heuristic weight: beyond it the search keys (g + w h) lose every digit of g
#: (and overflow near 1e308), so the search would be a greedy one that can miss the goal.
MAX_HEURISTIC_WEIGHT = 1e6


def weight_factor(heuristic_weight: float) -> float:
    if heuristic_weight.__class__ is float and heuristic_weight == 1.0:  # the default
        return 1.0 + TIE_BREAK
    if isinstance(heuristic_weight, bool) or not isinstance(
        heuristic_weight, (int, float, np.integer, np.floating)
    ):
        raise ValueError(f"heuristic_weight must be a number >= 1, got {heuristic_weight!r}")
    w = float(heuristic_weight)
    if not math.isfinite(w) or w < 1.0 or w > MAX_HEURISTIC_WEIGHT:
        raise ValueError(
            f"heuristic_weight must lie in [1, {MAX_HEURISTIC_WEIGHT:g}], got {heuristic_weight!r}"
        )
    return max(w, 1.0 + TIE_BREAK)


def bidirectional_kind(factor: float) -> Literal["nba", "bi"]:
    """NBA* for exact searches; average potentials (whose w-bound is proven) when w > 1."""
    return "nba" if factor <= 1.0 + TIE_BREAK else "bi"


_MODES = {Heuristic.NONE: MODE_NONE, Heuristic.OCTILE: MODE_OCTILE,
          Heuristic.LANDMARKS: MODE_LANDMARKS}


def factor_of(spec: PlannerSpec, heuristic_weight: float) -> float:
    """The heuristic's factor in the heap keys of ``spec``'s search (1 without one)."""
    return weight_factor(heuristic_weight) if spec.weighted else 1.0


def run_spec(q: Query, spec: PlannerSpec, factor: float, landmarks: Landmarks | None = None,
             prep_seconds: float = 0.0) -> PlanResult:
    """Run the compiled search of the built-in planner ``spec`` on ``q``."""
    if spec.search is None:
        raise ValueError(f"planner {spec.name!r} has no compiled search")
    kind = "uni" if spec.search is Search.UNIDIRECTIONAL else bidirectional_kind(factor)
    return run(q, spec.name, kind, _MODES[spec.heuristic], factor, landmarks, prep_seconds)


@dataclass
class Query:
    """A validated query: the costmap, cost model, its graph and the flat start and goal."""

    costmap: Costmap
    model: CostModel
    graph: _graph.GridGraph
    start: int
    goal: int
    prep_seconds: float
    smoothing_threshold: float
    record_search: bool


def prepare(
    costmap: Any,
    start: Cell,
    goal: Cell,
    *,
    cost_model: Any = None,
    frame: Frame = "cell",
    smoothing_threshold: float = 0.0,
    record_search: bool = False,
    check_connected: bool = True,
) -> Query:
    """Validate the common arguments of every planner and find the graph (cached).

    With ``check_connected`` a goal outside the start's connected region is a NoPathError.
    """
    cm = as_costmap(costmap)
    model = as_model(cost_model)
    graph, built = _graph.graph_and_seconds(cm, model)
    q = prepare_on(
        graph,
        cm,
        start,
        goal,
        model=model,
        frame=frame,
        smoothing_threshold=smoothing_threshold,
        record_search=record_search,
    )
    if check_connected and graph.labels[q.start] != graph.labels[q.goal]:
        raise NoPathError(
            f"goal {divmod(q.goal, graph.width)} cannot be reached from start "
            f"{divmod(q.start, graph.width)}: they lie in different connected regions"
        )
    q.prep_seconds = built  # building the graph; 0 when it was cached
    return q


def prepare_on(
    graph: Any,
    costmap: Any,
    start: Cell,
    goal: Cell,
    *,
    model: CostModel,
    frame: Frame = "cell",
    smoothing_threshold: float = 0.0,
    record_search: bool = False,
) -> Query:
    """Validate a query on a given graph (and the costmap it reads: costs, shape, frame)."""
    if (
        isinstance(smoothing_threshold, bool)
        or not isinstance(smoothing_threshold, (int, float, np.integer, np.floating))
        or not (math.isfinite(smoothing_threshold) and smoothing_threshold >= 0)
    ):
        raise ValueError(
            f"smoothing_threshold must be finite and >= 0, got {smoothing_threshold!r}"
        )
    s = cell_index("start", start, costmap, graph, frame)
    t = cell_index("goal", goal, costmap, graph, frame)
    return Query(costmap, model, graph, s, t, 0.0, float(smoothing_threshold), bool(record_search))


def run(
    q: Query,
    name: str,
    kind: Literal["uni", "bi", "nba", "thesis"],
    mode: int,
    factor: float,
    landmarks: Landmarks | None = None,
    prep_seconds: float = 0.0,
) -> PlanResult:
    """Run one kernel on the graph's workspace and build the result."""
    graph, model, s, t = q.graph, q.model, q.start, q.goal
    table, ds, dt = _EMPTY_TABLE, _EMPTY_ROW, _EMPTY_ROW
    if landmarks is not None:
        table = landmarks.table
        dt = table[t]
        if kind != "uni":
            ds = table[s]
    gargs = (
        graph.cval,
        graph.nbr,
        graph.offsets,
        graph.steps,
        graph.width,
        model.alpha,
        model.beta,
        s,
        t,
    )
    ws = graph.workspace
    with ws.lock:
        t0 = time.perf_counter()
        stages: list[tuple[Literal["uni", "bi", "nba", "thesis"], int]] = [(kind, _UNBOUNDED)]
        if kind == "nba" and mode == MODE_LANDMARKS:
            span = int(octile(s, t, graph.width) + 1)
            stages = [(k, _UNBOUNDED if b is None else b * span + BUDGET_FLOOR)
                      for k, b in MLB_STAGES]
        kind, budget = stages.pop(0)
        expansions_before = 0
        while True:
            qid = ws.next_qid()
            heaps = (ws.heap_keys[0], ws.heap_vals[0], ws.heap_keys[1], ws.heap_vals[1])
            if kind == "uni":
                _, expansions, status = uni_search(
                    *gargs,
                    mode,
                    table,
                    dt,
                    factor,
                    ws.g[0],
                    ws.par[0],
                    ws.stamp[0],
                    ws.pot,
                    ws.closed[0],
                    qid,
                    *heaps[:2],
                    budget,
                )
            elif kind == "nba":
                _, meet, expansions, status = nba_search(
                    *gargs,
                    mode,
                    table,
                    ds,
                    dt,
                    factor,
                    *ws.g,
                    *ws.par,
                    *ws.stamp,
                    ws.pot,
                    ws.pot2,
                    ws.pot_stamp,
                    ws.closed[0],
                    qid,
                    *heaps,
                    budget,
                )
            elif kind == "bi":
                _, meet, expansions, status = bidir_search(
                    *gargs,
                    mode,
                    table,
                    ds,
                    dt,
                    factor,
                    *ws.g,
                    *ws.par,
                    *ws.stamp,
                    ws.pot,
                    ws.pot2,
                    ws.pot_stamp,
                    qid,
                    *heaps,
                )
            else:
                _, meet, expansions, status = thesis_search(
                    *gargs,
                    table,
                    ds,
                    dt,
                    graph.cval,
                    *ws.g,
                    *ws.par,
                    *ws.stamp,
                    *ws.closed,
                    qid,
                    *heaps,
                )
            if status == STATUS_BUDGET:
                # this stage's search does badly on this query: the next one takes over
                # (all are exact; the budget bounds the waste)
                expansions_before += expansions
                kind, budget = stages.pop(0)
                continue
            if status != STATUS_HEAP_FULL:
                break
            ws.grow_heaps(2 * ws.heap_capacity)
        expansions += expansions_before
        if status == STATUS_NO_PATH:
            raise NoPathError(
                f"goal {divmod(t, graph.width)} is unreachable from {divmod(s, graph.width)}"
            )
        two_sided = kind != "uni"
        extracted = extract_chain(ws.par[0], ws.par[1], meet if two_sided else t, two_sided,
                                  graph.cval, q.costmap.costs.ravel(), graph.width,
                                  model.alpha, model.beta)
        searched = None
        if q.record_search:  # read the stamps under the lock, and keep it out of the timing
            t_rec = time.perf_counter()
            searched = ws.stamp[0] == qid
            if kind != "uni":
                searched |= ws.stamp[1] == qid
            searched = searched.reshape(graph.shape)
            t0 += time.perf_counter() - t_rec
    return finish(q, name, extracted, expansions, t0, q.prep_seconds + prep_seconds, searched)


def smooth_cells(
    graph: _graph.GridGraph, rc: NDArray[np.int64], threshold: float
) -> NDArray[np.int64]:
    """Indices of the waypoints the smoothing keeps of the path ``rc`` on ``graph``."""
    tables = graph.sight_tables
    clear, zero, clearance = (_NO_CLEAR, _NO_ZERO, _NO_CLEARANCE) if tables is None else tables
    return smooth(
        rc, graph.width, graph.passable_flat, graph.cval, threshold, graph.model.corner_cutting,
        clear, tables is not None, zero, clearance,
    )


def extract_flat(q: Query, flat: NDArray[np.int64]) -> Extracted:
    """:data:`Extracted` of the path ``flat`` (flat cells, start first) on ``q``'s graph."""
    graph, model = q.graph, q.model
    return extract(flat, graph.cval, q.costmap.costs.ravel(), graph.width, model.alpha,
                   model.beta)


def finish(
    q: Query,
    name: str,
    extracted: Extracted,
    expansions: int,
    t_start: float,
    prep: float,
    searched: NDArray[np.bool_] | None,
    smoother: Callable[[NDArray[np.int64]], NDArray[np.int64]] | None = None,
) -> PlanResult:
    """Smoothing of a found path (:data:`Extracted`), and the :class:`PlanResult`; the
    search's seconds run from ``t_start`` to now (its extraction included).
    ``smoother``: the indices the smoothing keeps of a path, instead of
    :func:`smooth_cells` on the query's graph."""
    graph, cm = q.graph, q.costmap
    rc, cost, straight, diagonal, top = extracted
    seconds = time.perf_counter() - t_start
    keep = (smooth_cells(graph, rc, q.smoothing_threshold) if smoother is None
            else smoother(rc))
    smoothing_seconds = time.perf_counter() - t_start - seconds
    length = float(straight + math.sqrt(2.0) * diagonal)
    return PlanResult.owning(
        planner=name,
        path=rc,
        waypoints=rc[keep],
        cost=float(cost),
        length=length * cm.resolution,
        max_cost=int(top),
        expansions=int(expansions),
        seconds=seconds,
        smoothing_seconds=smoothing_seconds,
        preprocessing_seconds=prep,
        resolution=cm.resolution,
        origin=cm.origin,
        searched=searched,
    )
