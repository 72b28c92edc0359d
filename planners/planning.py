"""The four planners behind one signature, and ``plan`` to call any of them by name.

All four solve the same problem (the cost model of :mod:`planners.cost_model`) and return
the same optimal cost, up to a relative 1e-10 from tie-breaking (see :func:`mlb_astar`).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from . import _graph
from ._kernels.bidirectional import bidir_search, thesis_search
from ._kernels.search import (
    MODE_LANDMARKS,
    MODE_NONE,
    MODE_OCTILE,
    STATUS_HEAP_FULL,
    STATUS_NO_PATH,
    join,
    path_cost,
    trace,
    uni_search,
)
from ._kernels.smoothing import smooth
from .cost_model import CostModel
from .costmap import INSCRIBED, LETHAL, UNKNOWN, Costmap
from .errors import CostmapError, InvalidCellError, NoPathError
from .landmarks import Landmarks
from .result import PlanResult

__all__ = [
    "PLANNERS",
    "astar",
    "bidirectional_astar",
    "dijkstra",
    "distance_field",
    "mlb_astar",
    "plan",
]

#: Heap keys are g + (1 + TIE_BREAK) * h: among equal f the deeper node goes first, which
#: cuts expansions several-fold on grids; the cost stays within a relative TIE_BREAK of optimal.
TIE_BREAK = 1e-10
#: Default number of landmarks of ``mlb_astar`` (chosen by benchmarks/planners.py).
DEFAULT_LANDMARKS = 16
DEFAULT_STRATEGY = "sectors"

Cell = Sequence[float] | NDArray[Any]
Frame = Literal["cell", "world"]
_EMPTY_TABLE = np.zeros((1, 1))
_EMPTY_ROW = np.zeros(1)


def _as_costmap(costmap: Costmap | NDArray[np.uint8]) -> Costmap:
    if isinstance(costmap, Costmap):
        return costmap
    if isinstance(costmap, np.ndarray):
        return Costmap(costmap)
    raise CostmapError(
        f"costmap must be a planners.Costmap or a 2-D uint8 array, got {type(costmap).__name__}"
    )


def _as_model(cost_model: CostModel | str | None) -> CostModel:
    if cost_model is None:
        return CostModel.thesis()
    if isinstance(cost_model, str):
        return CostModel.preset(cost_model)
    if isinstance(cost_model, CostModel):
        return cost_model
    raise CostmapError(
        f"cost_model must be a CostModel or 'thesis'/'uniform', got {type(cost_model).__name__}"
    )


def _describe(cost: int) -> str:
    if cost == LETHAL:
        return "cost 254, lethal"
    if cost == INSCRIBED:
        return "cost 253, inscribed"
    if cost == UNKNOWN:
        return "cost 255, unknown"
    return f"cost {cost}"


def _cell(name: str, value: Cell, costmap: Costmap, graph: _graph.GridGraph, frame: Frame) -> int:
    """Validate a start or goal and return its flat index."""
    a = np.asarray(value)
    if a.shape != (2,) or a.dtype == np.bool_ or not np.issubdtype(a.dtype, np.number):
        raise InvalidCellError(f"{name} must be a pair of numbers, got {value!r}")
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
            f"{where} is on an impassable cell ({_describe(int(costmap.costs[r, c]))})"
        )
    return r * w + c


def _weight(heuristic_weight: float) -> float:
    if isinstance(heuristic_weight, bool) or not isinstance(
        heuristic_weight, (int, float, np.integer, np.floating)
    ):
        raise ValueError(f"heuristic_weight must be a number >= 1, got {heuristic_weight!r}")
    w = float(heuristic_weight)
    if not math.isfinite(w) or w < 1.0:
        raise ValueError(f"heuristic_weight must be finite and >= 1, got {heuristic_weight!r}")
    return max(w, 1.0 + TIE_BREAK)


def _prepare(
    costmap: Any, start: Cell, goal: Cell, cost_model: Any, frame: Frame, smoothing_threshold: float
) -> tuple[Costmap, CostModel, _graph.GridGraph, int, int, float]:
    cm = _as_costmap(costmap)
    model = _as_model(cost_model)
    if not isinstance(smoothing_threshold, (int, float, np.integer, np.floating)) or not (
        math.isfinite(smoothing_threshold) and smoothing_threshold >= 0
    ):
        raise ValueError(
            f"smoothing_threshold must be finite and >= 0, got {smoothing_threshold!r}"
        )
    t0 = time.perf_counter()
    graph = _graph.graph_for(cm, model)
    s = _cell("start", start, cm, graph, frame)
    t = _cell("goal", goal, cm, graph, frame)
    if graph.labels[s] != graph.labels[t]:
        raise NoPathError(
            f"goal {divmod(t, graph.width)} cannot be reached from start {divmod(s, graph.width)}: "
            "they lie in different connected regions"
        )
    return cm, model, graph, s, t, time.perf_counter() - t0


def _finish(
    name: str,
    cm: Costmap,
    model: CostModel,
    graph: _graph.GridGraph,
    flat: NDArray[np.int64],
    expansions: int,
    t_start: float,
    prep: float,
    smoothing_threshold: float,
) -> PlanResult:
    w = graph.width
    cost = path_cost(flat, graph.cval, w, model.alpha, model.beta)
    rc = np.stack(np.divmod(flat, w), axis=1)
    seconds = time.perf_counter() - t_start
    keep = smooth(
        rc, w, graph.passable_flat, graph.cval, float(smoothing_threshold), model.corner_cutting
    )
    smoothing_seconds = time.perf_counter() - t_start - seconds
    steps = np.abs(np.diff(rc, axis=0)).sum(axis=1)
    length = float(np.count_nonzero(steps == 1) + math.sqrt(2.0) * np.count_nonzero(steps == 2))
    return PlanResult(
        planner=name,
        path=rc,
        waypoints=rc[keep],
        cost=float(cost),
        length=length * cm.resolution,
        max_cost=int(cm.costs.ravel()[flat].max()),
        expansions=int(expansions),
        seconds=seconds,
        smoothing_seconds=smoothing_seconds,
        preprocessing_seconds=prep,
        resolution=cm.resolution,
        origin=cm.origin,
    )


def _run_uni(
    name: str,
    mode: int,
    costmap: Any,
    start: Cell,
    goal: Cell,
    cost_model: Any,
    frame: Frame,
    smoothing_threshold: float,
    factor: float,
    landmarks: Landmarks | None = None,
    prep_extra: float = 0.0,
) -> PlanResult:
    cm, model, graph, s, t, prep = _prepare(
        costmap, start, goal, cost_model, frame, smoothing_threshold
    )
    table, dt = _EMPTY_TABLE, _EMPTY_ROW
    if landmarks is not None:
        table, dt = landmarks.table, landmarks.table[t]
    ws = graph.workspace
    with ws.lock:
        t0 = time.perf_counter()
        while True:
            qid = ws.next_qid()
            _g_t, expansions, status = uni_search(
                graph.cval,
                graph.nbr,
                graph.offsets,
                graph.steps,
                graph.width,
                model.alpha,
                model.beta,
                s,
                t,
                mode,
                table,
                dt,
                factor,
                ws.g[0],
                ws.par[0],
                ws.stamp[0],
                ws.pot,
                qid,
                ws.heap_keys[0],
                ws.heap_vals[0],
            )
            if status != STATUS_HEAP_FULL:
                break
            ws.grow_heaps(2 * ws.heap_capacity)
        if status == STATUS_NO_PATH:
            raise NoPathError(
                f"goal {divmod(t, graph.width)} is unreachable from {divmod(s, graph.width)}"
            )
        flat = trace(ws.par[0], t)
    return _finish(
        name, cm, model, graph, flat, expansions, t0, prep + prep_extra, smoothing_threshold
    )


def _run_bi(
    name: str,
    mode: int,
    costmap: Any,
    start: Cell,
    goal: Cell,
    cost_model: Any,
    frame: Frame,
    smoothing_threshold: float,
    factor: float,
    landmarks: Landmarks | None = None,
    prep_extra: float = 0.0,
    thesis: bool = False,
) -> PlanResult:
    cm, model, graph, s, t, prep = _prepare(
        costmap, start, goal, cost_model, frame, smoothing_threshold
    )
    table, ds, dt = _EMPTY_TABLE, _EMPTY_ROW, _EMPTY_ROW
    if landmarks is not None:
        table, ds, dt = landmarks.table, landmarks.table[s], landmarks.table[t]
    ws = graph.workspace
    with ws.lock:
        t0 = time.perf_counter()
        while True:
            qid = ws.next_qid()
            if thesis:
                _, meet, expansions, status = thesis_search(
                    graph.cval,
                    graph.nbr,
                    graph.offsets,
                    graph.steps,
                    graph.width,
                    model.alpha,
                    model.beta,
                    s,
                    t,
                    table,
                    ds,
                    dt,
                    graph.cval,
                    ws.g[0],
                    ws.g[1],
                    ws.par[0],
                    ws.par[1],
                    ws.stamp[0],
                    ws.stamp[1],
                    ws.closed[0],
                    ws.closed[1],
                    qid,
                    ws.heap_keys[0],
                    ws.heap_vals[0],
                    ws.heap_keys[1],
                    ws.heap_vals[1],
                )
            else:
                _, meet, expansions, status = bidir_search(
                    graph.cval,
                    graph.nbr,
                    graph.offsets,
                    graph.steps,
                    graph.width,
                    model.alpha,
                    model.beta,
                    s,
                    t,
                    mode,
                    table,
                    ds,
                    dt,
                    factor,
                    ws.g[0],
                    ws.g[1],
                    ws.par[0],
                    ws.par[1],
                    ws.stamp[0],
                    ws.stamp[1],
                    ws.pot,
                    ws.pot_stamp,
                    qid,
                    ws.heap_keys[0],
                    ws.heap_vals[0],
                    ws.heap_keys[1],
                    ws.heap_vals[1],
                )
            if status != STATUS_HEAP_FULL:
                break
            ws.grow_heaps(2 * ws.heap_capacity)
        if status == STATUS_NO_PATH:
            raise NoPathError(
                f"goal {divmod(t, graph.width)} is unreachable from {divmod(s, graph.width)}"
            )
        flat = join(ws.par[0], ws.par[1], meet)
    return _finish(
        name, cm, model, graph, flat, expansions, t0, prep + prep_extra, smoothing_threshold
    )


def dijkstra(
    costmap: Costmap,
    start: Cell,
    goal: Cell,
    *,
    cost_model: CostModel | str | None = None,
    frame: Frame = "cell",
    smoothing_threshold: float = 0.0,
) -> PlanResult:
    """Dijkstra's algorithm from start to goal (stops when the goal is settled). Exact.

    Parameters
    ----------
    costmap : Costmap or ndarray of uint8
        The grid. Pass a :class:`Costmap` object to reuse its cached graph across calls.
    start, goal : pair of int or float
        ``(row, col)`` cells, or ``(x, y)`` [m] with ``frame="world"``.
    cost_model : CostModel or {"thesis", "uniform"}, optional
        Default ``CostModel.thesis()``.
    frame : {"cell", "world"}
        How to read ``start`` and ``goal``.
    smoothing_threshold : float
        theta of the line-of-sight smoothing that makes ``waypoints``.

    Returns
    -------
    PlanResult

    Raises
    ------
    InvalidCellError
        Start or goal out of bounds or impassable.
    NoPathError
        The goal is unreachable.

    Examples
    --------
    >>> import numpy as np
    >>> from planners import Costmap
    >>> cm = Costmap.from_occupancy(np.zeros((10, 10), bool))
    >>> round(dijkstra(cm, (0, 0), (9, 9), cost_model="uniform").cost, 4)
    12.7279
    """
    return _run_uni(
        "dijkstra", MODE_NONE, costmap, start, goal, cost_model, frame, smoothing_threshold, 1.0
    )


def astar(
    costmap: Costmap,
    start: Cell,
    goal: Cell,
    *,
    cost_model: CostModel | str | None = None,
    frame: Frame = "cell",
    smoothing_threshold: float = 0.0,
    heuristic_weight: float = 1.0,
) -> PlanResult:
    """A* with the octile-distance heuristic (admissible: every weight is >= its step).

    Ties in f go to the deeper node (keys g + (1 + 1e-10) h). ``heuristic_weight=w > 1``
    gives weighted A*, cost <= w x optimum. Other parameters as for :func:`dijkstra`.

    Examples
    --------
    >>> import numpy as np
    >>> from planners import Costmap
    >>> cm = Costmap.from_occupancy(np.zeros((10, 10), bool))
    >>> astar(cm, (0, 0), (9, 9)).path.shape
    (10, 2)
    """
    return _run_uni(
        "astar",
        MODE_OCTILE,
        costmap,
        start,
        goal,
        cost_model,
        frame,
        smoothing_threshold,
        _weight(heuristic_weight),
    )


def bidirectional_astar(
    costmap: Costmap,
    start: Cell,
    goal: Cell,
    *,
    cost_model: CostModel | str | None = None,
    frame: Frame = "cell",
    smoothing_threshold: float = 0.0,
    heuristic_weight: float = 1.0,
) -> PlanResult:
    """Bidirectional A* with octile heuristics and average potentials. Exact.

    The stopping rule is that of :func:`mlb_astar`. Other parameters as for :func:`astar`.

    Examples
    --------
    >>> import numpy as np
    >>> from planners import Costmap
    >>> cm = Costmap.from_occupancy(np.zeros((10, 10), bool))
    >>> round(bidirectional_astar(cm, (0, 0), (9, 9), cost_model="uniform").cost, 4)
    12.7279
    """
    return _run_bi(
        "bidirectional_astar",
        MODE_OCTILE,
        costmap,
        start,
        goal,
        cost_model,
        frame,
        smoothing_threshold,
        _weight(heuristic_weight),
    )


def _landmarks_for(
    cm: Costmap, model: CostModel, landmarks: Landmarks | None, key: tuple
) -> tuple[Landmarks, float]:
    if landmarks is not None:
        if not isinstance(landmarks, Landmarks):
            raise TypeError(
                f"landmarks must be a planners.Landmarks, got {type(landmarks).__name__}"
            )
        landmarks.check(cm, model)
        return landmarks, 0.0
    graph = _graph.graph_for(cm, model)
    with graph.lock:
        lm = graph.landmarks.get(key)
        if lm is None:
            strategy, count = key
            lm = Landmarks.build(cm, model, count=count, strategy=strategy)
            graph.landmarks[key] = lm
            return lm, lm.seconds
    return lm, 0.0


def mlb_astar(
    costmap: Costmap,
    start: Cell,
    goal: Cell,
    *,
    cost_model: CostModel | str | None = None,
    frame: Frame = "cell",
    smoothing_threshold: float = 0.0,
    heuristic_weight: float = 1.0,
    landmarks: Landmarks | None = None,
    variant: Literal["exact", "thesis"] = "exact",
) -> PlanResult:
    """MLB A*: Multi-Landmark Bidirectional A*. Exact by default.

    Heuristic: ``max(landmark lower bound, octile)``, where the landmark bound is
    ``max_L |d(L, v) - d(L, t)|`` (ALT); it is admissible and consistent because the edge
    weights are symmetric and the tables exact.

    Bidirectional search with consistent average potentials: with pi_t(v) the heuristic to
    the goal and pi_s(v) the heuristic from the start, p(v) = (pi_t(v) - pi_s(v)) / 2. The
    forward search orders cells by gf + p, the backward search by gr - p, and the side with
    the smaller top key expands. mu is the cheapest start-goal cost found where the two
    searches' labels meet. **Stopping rule: stop when top_f + top_r >= mu**; then mu is
    optimal (every remaining path through an open cell costs at least top_f + top_r).
    Ties go to the deeper cell (potentials scaled by 1 + 1e-10, labels corrected when they
    improve), which keeps the cost within a relative 1e-10 of optimal. With
    ``heuristic_weight=w > 1`` the potentials are scaled by w and the cost is at most
    w x optimum.

    Parameters
    ----------
    costmap, start, goal, cost_model, frame, smoothing_threshold
        As for :func:`dijkstra`.
    heuristic_weight : float
        w >= 1; bounded-suboptimal search for w > 1.
    landmarks : Landmarks, optional
        Precomputed tables (e.g. :meth:`Landmarks.load`). Default: 16 landmarks by angle
        sectors, built on the first call and cached on the costmap object.
    variant : {"exact", "thesis"}
        ``"thesis"`` runs the thesis's algorithm as published, to show what it costs: the
        corner-and-centre landmarks, the heuristic times (1 + 5 C[v] / 255), and a stop at
        the first cell both searches closed. It is not optimal.

    Examples
    --------
    >>> import numpy as np
    >>> from planners import Costmap
    >>> occ = np.zeros((30, 40), bool); occ[5:25, 20] = True
    >>> cm = Costmap.from_occupancy(occ, inflation=None)
    >>> r = mlb_astar(cm, (15, 2), (15, 37))
    >>> r.path[0].tolist(), r.path[-1].tolist(), r.cost == dijkstra(cm, (15, 2), (15, 37)).cost
    ([15, 2], [15, 37], True)
    """
    cm = _as_costmap(costmap)
    model = _as_model(cost_model)
    factor = _weight(heuristic_weight)
    if variant == "thesis":
        if heuristic_weight != 1.0:
            raise ValueError("variant='thesis' has its own heuristic; leave heuristic_weight at 1")
        lm, prep = _landmarks_for(cm, model, None, ("thesis", 5))
        return _run_bi(
            "mlb_astar[thesis]",
            MODE_LANDMARKS,
            cm,
            start,
            goal,
            model,
            frame,
            smoothing_threshold,
            1.0,
            lm,
            prep,
            thesis=True,
        )
    if variant != "exact":
        raise ValueError(f"variant must be 'exact' or 'thesis', got {variant!r}")
    lm, prep = _landmarks_for(cm, model, landmarks, (DEFAULT_STRATEGY, DEFAULT_LANDMARKS))
    return _run_bi(
        "mlb_astar",
        MODE_LANDMARKS,
        cm,
        start,
        goal,
        model,
        frame,
        smoothing_threshold,
        factor,
        lm,
        prep,
    )


PLANNERS: dict[str, Callable[..., PlanResult]] = {
    "mlb_astar": mlb_astar,
    "astar": astar,
    "bidirectional_astar": bidirectional_astar,
    "dijkstra": dijkstra,
}


def plan(
    costmap: Costmap,
    start: Cell,
    goal: Cell,
    planner: str = "mlb_astar",
    **options: Any,
) -> PlanResult:
    """Plan with any planner by name: ``"mlb_astar"``, ``"astar"``, ``"bidirectional_astar"``
    or ``"dijkstra"``. ``options`` go to that planner (see each one).

    Examples
    --------
    >>> import numpy as np
    >>> from planners import Costmap
    >>> cm = Costmap.from_occupancy(np.zeros((10, 10), bool))
    >>> [round(plan(cm, (0, 0), (9, 5), p, cost_model="uniform").cost, 4) for p in PLANNERS]
    [11.0711, 11.0711, 11.0711, 11.0711]
    """
    fn = PLANNERS.get(planner)
    if fn is None:
        raise ValueError(f"unknown planner {planner!r}; choose one of {sorted(PLANNERS)}")
    return fn(costmap, start, goal, **options)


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
    cm = _as_costmap(costmap)
    model = _as_model(cost_model)
    graph = _graph.graph_for(cm, model)
    s = _cell("source", source, cm, graph, frame)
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

    cm = _as_costmap(costmap)
    model = _as_model(cost_model)
    graph = _graph.graph_for(cm, model)
    rows, cols, data = [], [], []
    idx = np.arange(graph.n)
    for d in range(8):
        u = idx[(graph.nbr >> d) & 1 == 1]
        v = u + graph.offsets[d]
        cu, cv = graph.cval[u], graph.cval[v]
        data.append(
            graph.steps[d] * (1 + model.alpha * (cu + cv) / 2 + model.beta * np.abs(cu - cv))
        )
        rows.append(u)
        cols.append(v)
    return csr_matrix(
        (np.concatenate(data), (np.concatenate(rows), np.concatenate(cols))),
        shape=(graph.n, graph.n),
    )


__all__ += ["to_csgraph"]
