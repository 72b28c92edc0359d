"""The four planners behind one signature, and ``plan`` to call any of them by name.

All four solve the same problem (the cost model of :mod:`planners.cost_model`) and return
the same optimal cost, up to a relative 1e-10 from tie-breaking (see :func:`mlb_astar`).
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from contextvars import ContextVar
from typing import Any, Literal

from . import _core, _graph
from ._core import Cell, Frame
from ._kernels.search import MODE_LANDMARKS
from .cost_model import CostModel
from .costmap import Costmap
from .landmarks import STRATEGIES as PLANNER_STRATEGIES
from .landmarks import Landmarks, TableBudgetError
from .registry import PLANNERS, Heuristic, PlannerSpec, Search, planner_spec, register_planner
from .result import PlanResult

__all__ = [
    "PLANNERS", "astar", "bidirectional_astar", "default_landmarks", "dijkstra",
    "landmark_default", "mlb_astar", "plan",
]

#: Default landmarks of ``mlb_astar`` on a map it is given (built once per costmap and
#: cost model, then cached): 16 sectors, then 32 farthest-point landmarks (planner suite,
#: docs/planners.md "Landmark tables for static maps"); where 48 tables do not fit
#: ``Landmarks.budget_bytes``, the 16 sectors.
DEFAULT_LANDMARKS = 48
DEFAULT_STRATEGY = "hybrid"
#: Tables for maps whose tables are rebuilt often (the replanner, the dynamic and fleet
#: envs' floors): the 16 sectors, a third of the build.
REBUILT_LANDMARKS = 16
REBUILT_STRATEGY = "sectors"
_DEFAULT_KEY: ContextVar[tuple[str, int]] = ContextVar(
    "landmark_default", default=(DEFAULT_STRATEGY, DEFAULT_LANDMARKS))


@contextmanager
def landmark_default(strategy: str = REBUILT_STRATEGY,
                     count: int = REBUILT_LANDMARKS) -> Iterator[None]:
    """Inside the block (this thread and context), ``mlb_astar``'s default tables and
    :func:`default_landmarks` are ``Landmarks.build(strategy=strategy, count=count)``,
    cached per costmap beside the other defaults. The default arguments are the tables of
    maps rebuilt often (16 sectors).

    Examples
    --------
    >>> import numpy as np
    >>> cm = Costmap.from_occupancy(np.zeros((20, 30), bool), inflation=None)
    >>> with landmark_default():
    ...     default_landmarks(cm).count
    16
    """
    if strategy not in PLANNER_STRATEGIES:
        raise ValueError(f"unknown landmark strategy {strategy!r}; choose one of "
                         f"{PLANNER_STRATEGIES}")
    if isinstance(count, bool) or not isinstance(count, int) or count < 1:
        raise ValueError(f"count must be an int >= 1, got {count!r}")
    token = _DEFAULT_KEY.set((strategy, count))
    try:
        yield
    finally:
        _DEFAULT_KEY.reset(token)
#: The kinds of search stage MLB A* can run: the one-sided search and NBA*.
STAGE_KINDS = ("uni", "nba")


def active_search_stages() -> tuple[tuple[str, int | None], ...]:
    """The search stages exact MLB A* runs now (see :func:`search_stages`): a key for
    caches of its paths, since other stages may pick other paths among equal-cost ones.

    Examples
    --------
    >>> active_search_stages()
    (('uni', None),)
    """
    return tuple(_core.MLB_STAGES)


@contextmanager
def search_stages(stages: Sequence[tuple[str, int | None]]) -> Iterator[None]:
    """Run exact MLB A* with these search stages inside the block (benchmarks, studies).

    Each stage is ``(kind, budget)``, kind in :data:`STAGE_KINDS`; every stage but the last
    gives up after ``budget`` x (octile distance + 1) + 1000 expansions and hands the query
    to the next; the last has no budget (None). The default is one stage,
    ``(("uni", None),)``; the former default was ``(("nba", 5), ("uni", None))``. Not
    thread-safe: it sets the stages for every query of the process while the block runs.

    Examples
    --------
    >>> import numpy as np
    >>> cm = Costmap.from_occupancy(np.zeros((20, 30), bool), inflation=None)
    >>> with search_stages([("nba", 5), ("uni", None)]):
    ...     round(mlb_astar(cm, (0, 0), (19, 29)).cost, 3)
    36.87
    """
    plan = tuple(stages)
    if not plan:
        raise ValueError("stages must hold at least one (kind, budget) stage, got none")
    for i, stage in enumerate(plan):
        if (not isinstance(stage, tuple) or len(stage) != 2 or stage[0] not in STAGE_KINDS):
            raise ValueError(f"stage {i} must be (kind, budget) with kind in {STAGE_KINDS}, "
                             f"got {stage!r}")
        last = i == len(plan) - 1
        budget = stage[1]
        if last and budget is not None:
            raise ValueError(f"the last stage takes no budget (None), got {stage!r}")
        if not last and (isinstance(budget, bool) or not isinstance(budget, int) or budget < 0):
            raise ValueError(f"stage {i}'s budget must be an int >= 0, got {budget!r}")
    before = _core.MLB_STAGES
    _core.MLB_STAGES = plan  # type: ignore[assignment]
    try:
        yield
    finally:
        _core.MLB_STAGES = before


def dijkstra(
    costmap: Costmap,
    start: Cell,
    goal: Cell,
    *,
    cost_model: CostModel | str | None = None,
    frame: Frame = "cell",
    smoothing_threshold: float = 0.0,
    record_search: bool = False,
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
    record_search : bool
        Keep the cells the search labelled in ``result.searched`` (for pictures).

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
    q = _core.prepare(
        costmap,
        start,
        goal,
        cost_model=cost_model,
        frame=frame,
        smoothing_threshold=smoothing_threshold,
        record_search=record_search,
    )
    return _core.run_spec(q, _DIJKSTRA, 1.0)


def astar(
    costmap: Costmap,
    start: Cell,
    goal: Cell,
    *,
    cost_model: CostModel | str | None = None,
    frame: Frame = "cell",
    smoothing_threshold: float = 0.0,
    record_search: bool = False,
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
    factor = _core.weight_factor(heuristic_weight)
    q = _core.prepare(
        costmap,
        start,
        goal,
        cost_model=cost_model,
        frame=frame,
        smoothing_threshold=smoothing_threshold,
        record_search=record_search,
    )
    return _core.run_spec(q, _ASTAR, factor)


def bidirectional_astar(
    costmap: Costmap,
    start: Cell,
    goal: Cell,
    *,
    cost_model: CostModel | str | None = None,
    frame: Frame = "cell",
    smoothing_threshold: float = 0.0,
    record_search: bool = False,
    heuristic_weight: float = 1.0,
) -> PlanResult:
    """Bidirectional A* (NBA*) with octile heuristics. Exact.

    The search and its stopping rule are those of :func:`mlb_astar`, with the octile
    distance as the only heuristic. Other parameters as for :func:`astar`.

    Examples
    --------
    >>> import numpy as np
    >>> from planners import Costmap
    >>> cm = Costmap.from_occupancy(np.zeros((10, 10), bool))
    >>> round(bidirectional_astar(cm, (0, 0), (9, 9), cost_model="uniform").cost, 4)
    12.7279
    """
    factor = _core.weight_factor(heuristic_weight)
    q = _core.prepare(
        costmap,
        start,
        goal,
        cost_model=cost_model,
        frame=frame,
        smoothing_threshold=smoothing_threshold,
        record_search=record_search,
    )
    return _core.run_spec(q, _BIDIRECTIONAL, factor)


def _landmarks_for(
    q: _core.Query, landmarks: Landmarks | None, key: tuple[str, int]
) -> tuple[Landmarks, float]:
    """The given tables (checked), or the cached default ones; and build seconds spent."""
    if landmarks is not None:
        if not isinstance(landmarks, Landmarks):
            raise TypeError(
                f"landmarks must be a planners.Landmarks, got {type(landmarks).__name__}"
            )
        landmarks.check(q.costmap, q.model)
        return landmarks, 0.0
    return _cached_landmarks(q.costmap, q.model, q.graph, key)


def _cached_landmarks(costmap: Costmap, model: CostModel, graph: _graph.GridGraph,
                      key: tuple[str, int]) -> tuple[Landmarks, float]:
    """The tables cached on ``graph`` under ``key`` (built now if missing), and the build
    seconds spent by this call."""
    with graph.lock:
        lm: Landmarks | None = graph.landmarks.get(key)  # type: ignore[assignment]
        if lm is None:
            strategy, count = key
            try:
                lm = Landmarks.build(costmap, model, count=count, strategy=strategy)
            except TableBudgetError:
                if key != (DEFAULT_STRATEGY, DEFAULT_LANDMARKS):
                    raise
                # a map too large for 48 tables in the budget gets the 16 it got before
                lm = Landmarks.build(costmap, model, count=REBUILT_LANDMARKS,
                                     strategy=REBUILT_STRATEGY)
            graph.landmarks[key] = lm
            return lm, lm.seconds
    return lm, 0.0


def default_landmarks(costmap: Costmap, cost_model: CostModel | str | None = None) -> Landmarks:
    """The landmark tables ``mlb_astar`` uses on ``costmap`` by default: the ones cached on
    it (built now if no query built them yet), so others can share them (a
    :class:`Replanner`, say). Those are :data:`DEFAULT_STRATEGY` x
    :data:`DEFAULT_LANDMARKS`, or the ones a :func:`landmark_default` block sets.

    Examples
    --------
    >>> import numpy as np
    >>> cm = Costmap.from_occupancy(np.zeros((20, 30), bool), inflation=None)
    >>> default_landmarks(cm) is default_landmarks(cm), default_landmarks(cm).count
    (True, 48)
    """
    cm = _core.as_costmap(costmap)
    model = _core.as_model(cost_model)
    graph = _graph.graph_for(cm, model)
    return _cached_landmarks(cm, model, graph, _DEFAULT_KEY.get())[0]


def mlb_astar(
    costmap: Costmap,
    start: Cell,
    goal: Cell,
    *,
    cost_model: CostModel | str | None = None,
    frame: Frame = "cell",
    smoothing_threshold: float = 0.0,
    record_search: bool = False,
    heuristic_weight: float = 1.0,
    landmarks: Landmarks | None = None,
    variant: Literal["exact", "thesis"] = "exact",
) -> PlanResult:
    """MLB A*: Multi-Landmark Bidirectional A*. Exact by default.

    Heuristic: ``max(landmark lower bound, octile)``, where the landmark bound is
    ``max_L |d(L, v) - d(L, t)|`` (ALT); it is admissible and consistent because the edge
    weights are symmetric and the tables exact.

    The search runs in stages (:func:`search_stages`), each exact. By default
    that is the one-sided search on this heuristic alone (cells ordered by g + h, ties to
    the deeper cell), measured the fastest on the planner suite. The bidirectional stage is
    NBA* (Pijls & Post, 2009): the forward search orders cells by
    f_f = g_f + pi_t (pi_t the heuristic to the goal), the backward search by
    f_r = g_r + pi_s (pi_s the heuristic from the start), and the side with fewer open cells
    expands next. L is the cheapest start-goal cost found where the two searches' labels
    meet. A cell taken from one side is closed for both; it is rejected without expansion
    when ``g_f + pi_t >= L`` or ``g_f + F_r - pi_s >= L`` (F_r the other side's smallest f;
    mirrored for the backward side). **Stopping rule: stop when one side has no open cell
    left; L is then optimal**, since every cheaper start-goal path would run through a cell
    that neither test could reject. Ties go to the deeper cell (heuristics scaled by
    1 + 1e-10 in the heap keys, the rejection tests use the true values), which keeps the
    cost within a relative 1e-10 of optimal. A stage with a budget hands the query to the
    next one after budget x (octile distance + 1) + 1000 expansions. With
    ``heuristic_weight=w > 1`` the search switches to consistent average potentials
    ``p = (pi_t - pi_s) / 2`` scaled by w, which stop when ``top_f + top_r >= mu`` and give
    a cost of at most w x optimum.

    Parameters
    ----------
    costmap, start, goal, cost_model, frame, smoothing_threshold
        As for :func:`dijkstra`.
    heuristic_weight : float
        w >= 1; bounded-suboptimal search for w > 1.
    landmarks : Landmarks, optional
        Precomputed tables (e.g. :meth:`Landmarks.load`). Default: 16 landmarks by angle
        sectors and 32 farthest-point ones (``"hybrid"``, 48), built on the first call and
        cached on the costmap object; 16 sectors inside a :func:`landmark_default` block.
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
    >>> r.path[0].tolist(), r.path[-1].tolist(), round(r.cost, 6)
    ([15, 2], [15, 37], 43.284271)
    >>> abs(r.cost - dijkstra(cm, (15, 2), (15, 37)).cost) < 1e-9
    True
    """
    factor = _core.weight_factor(heuristic_weight)
    if variant not in ("exact", "thesis"):
        raise ValueError(f"variant must be 'exact' or 'thesis', got {variant!r}")
    if variant == "thesis" and (heuristic_weight != 1.0 or landmarks is not None):
        raise ValueError(
            "variant='thesis' uses its own corner-and-centre landmarks and heuristic; "
            "leave landmarks and heuristic_weight unset"
        )
    q = _core.prepare(
        costmap,
        start,
        goal,
        cost_model=cost_model,
        frame=frame,
        smoothing_threshold=smoothing_threshold,
        record_search=record_search,
    )
    if variant == "thesis":
        lm, prep = _landmarks_for(q, None, ("thesis", 5))
        return _core.run(q, "mlb_astar[thesis]", "thesis", MODE_LANDMARKS, 1.0, lm, prep)
    lm, prep = _landmarks_for(q, landmarks, _DEFAULT_KEY.get())
    return _core.run_spec(q, _MLB, factor, lm, prep)


# The built-in planners, in the order of :data:`PLANNERS` (colours: the thesis's).
_MLB = register_planner(PlannerSpec(
    "mlb_astar", mlb_astar, Search.BIDIRECTIONAL, Heuristic.LANDMARKS, needs_landmarks=True,
    colour=(220, 30, 30), label="MLB A*"), replace=True)
_ASTAR = register_planner(PlannerSpec(
    "astar", astar, Search.UNIDIRECTIONAL, Heuristic.OCTILE, colour=(20, 150, 40),
    label="A*"), replace=True)
_BIDIRECTIONAL = register_planner(PlannerSpec(
    "bidirectional_astar", bidirectional_astar, Search.BIDIRECTIONAL, Heuristic.OCTILE,
    colour=(200, 0, 200), label="Bidirectional A*"), replace=True)
_DIJKSTRA = register_planner(PlannerSpec(
    "dijkstra", dijkstra, Search.UNIDIRECTIONAL, Heuristic.NONE, colour=(30, 70, 220),
    label="Dijkstra"), replace=True)


def plan(
    costmap: Costmap,
    start: Cell,
    goal: Cell,
    planner: str | PlannerSpec = "mlb_astar",
    **options: Any,
) -> PlanResult:
    """Plan with any planner by name: ``"mlb_astar"``, ``"astar"``, ``"bidirectional_astar"``,
    ``"dijkstra"`` or one a user registered (:func:`~planners.register_planner`).
    ``options`` go to that planner (see each one).

    Examples
    --------
    >>> import numpy as np
    >>> from planners import Costmap
    >>> cm = Costmap.from_occupancy(np.zeros((10, 10), bool))
    >>> [round(plan(cm, (0, 0), (9, 5), p, cost_model="uniform").cost, 4) for p in PLANNERS]
    [11.0711, 11.0711, 11.0711, 11.0711]
    """
    return planner_spec(planner, incremental=False).function(costmap, start, goal, **options)
