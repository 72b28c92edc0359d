"""Many queries on one costmap at once: ``plan_many``, spread over the cores."""

from __future__ import annotations

import os
from collections.abc import Iterator, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from . import _core, _graph
from ._threads import on_threads
from .costmap import Costmap
from .errors import PlanningError
from .planning import PLANNERS, default_landmarks
from .result import PlanResult

__all__ = ["plan_many"]


def _pairs(name: str, cells: ArrayLike | Sequence[Any]) -> list[Any]:
    """The rows of an (N, 2) array of starts or goals (each row checked by the planner)."""
    if isinstance(cells, np.ndarray):
        if cells.ndim != 2 or cells.shape[1] != 2:
            raise ValueError(f"{name} must have shape (N, 2), got {cells.shape}")
        return list(cells)
    if isinstance(cells, (str, bytes)) or not isinstance(cells, Sequence):
        raise TypeError(f"{name} must be an (N, 2) array or a sequence of pairs, got "
                        f"{type(cells).__name__}")
    return list(cells)


def plan_many(
    costmap: Costmap,
    starts: ArrayLike,
    goals: ArrayLike,
    planner: str = "mlb_astar",
    *,
    threads: int | None = None,
    **options: Any,
) -> list[PlanResult | PlanningError]:
    """Plan every (start, goal) pair on one costmap, the pairs spread over threads.

    Each pair gets exactly what ``plan(costmap, start, goal, planner, **options)`` gives:
    its :class:`PlanResult`, or, where that would raise a :class:`PlanningError` (a start
    on an obstacle, an unreachable goal), the error itself in its place: one bad pair never
    costs the others. The compiled searches release the GIL, and every thread searches on
    its own workspace, so the queries run in parallel. Default landmark tables are built
    once, before the threads start.

    Parameters
    ----------
    costmap : Costmap or ndarray of uint8
    starts, goals : array_like, shape (N, 2)
        ``(row, col)`` cells, or ``(x, y)`` [m] with ``frame="world"``.
    planner : str
        A name of :data:`planners.PLANNERS`.
    threads : int, optional
        Worker threads (default: the number of cores, at most N).
    **options
        Options of that planner (``cost_model``, ``landmarks``, ``frame``, ...).

    Returns
    -------
    list of PlanResult or PlanningError
        One entry per pair, in order.

    Raises
    ------
    ValueError, TypeError
        Mismatched or malformed ``starts`` / ``goals``, an unknown planner, a bad
        ``threads``; an option the planner refuses (for every pair alike).

    Examples
    --------
    >>> import numpy as np
    >>> from planners import Costmap, NoPathError
    >>> occ = np.zeros((20, 20), bool); occ[:, 10] = True
    >>> cm = Costmap.from_occupancy(occ, inflation=None)
    >>> out = plan_many(cm, [(0, 0), (0, 0)], [(19, 9), (19, 19)])
    >>> round(out[0].cost, 4), isinstance(out[1], NoPathError)
    (22.7279, True)
    """
    fn = PLANNERS.get(planner)
    if fn is None:
        raise ValueError(f"unknown planner {planner!r}; choose one of {sorted(PLANNERS)}")
    s_list = _pairs("starts", starts)
    g_list = _pairs("goals", goals)
    if len(s_list) != len(g_list):
        raise ValueError(f"starts has {len(s_list)} pairs, goals {len(g_list)}")
    n = len(s_list)
    if threads is None:
        threads = os.cpu_count() or 1
    if isinstance(threads, bool) or not isinstance(threads, (int, np.integer)) or threads < 1:
        raise ValueError(f"threads must be an int >= 1, got {threads!r}")
    cm = _core.as_costmap(costmap)
    model = _core.as_model(options.get("cost_model"))
    if n == 0:
        return []
    if (
        fn is PLANNERS["mlb_astar"]
        and options.get("landmarks") is None
        and options.get("variant", "exact") == "exact"
    ):
        # built once, not by the first query of each thread, and the caller's default
        # (a landmark_default block does not reach the worker threads)
        options = {**options, "landmarks": default_landmarks(cm, model)}
    out: list[PlanResult | PlanningError | None] = [None] * n

    def plan_pairs(jobs: Iterator[int]) -> None:
        for i in jobs:
            try:
                out[i] = fn(cm, s_list[i], g_list[i], **options)
            except PlanningError as e:
                out[i] = e

    workers = min(int(threads), n)
    if workers == 1:  # on the graph's shared workspace, as plan does
        plan_pairs(iter(range(n)))
        return out  # type: ignore[return-value]
    graph = _graph.graph_for(cm, model)
    pool = graph.workspace_pool(workers)

    def work(jobs: Iterator[int], k: int) -> None:
        with _graph.own_workspace(graph, pool[k]):
            plan_pairs(jobs)

    on_threads(n, workers, work)
    return out  # type: ignore[return-value]
