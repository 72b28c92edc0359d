"""The measuring core of the planner benchmarks (``mlb-nav bench``, ``benchmarks/planners``).

A benchmark row is a planner with options (:class:`PlannerRow`): every planner of the
registry that plans once, then MLB A* as the thesis published it. :func:`time_row` runs a
row on query pairs (median seconds over repeats, expansions, costs, the last results);
:func:`scipy_field` times scipy's single-source Dijkstra on the CSR graph of
:func:`planners.to_csgraph`, the outside reference for the optimum.

Examples
--------
>>> import numpy as np, planners
>>> cm = planners.Costmap.from_occupancy(np.zeros((20, 30), bool))
>>> model = planners.CostModel.thesis()
>>> rows = planner_rows()
>>> [r.key for r in rows]
['mlb_astar', 'astar', 'bidirectional_astar', 'dijkstra', 'mlb_astar[thesis]']
>>> t = time_row(rows[0], cm, [((0, 0), (19, 29))], repeats=2, cost_model=model)
>>> seconds, d = scipy_field(planners.to_csgraph(cm, model), (0, 0), cm.shape[1], repeats=2)
>>> bool(abs(t.costs[0] - d[19 * 30 + 29]) < 1e-9)
True
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .cost_model import CostModel
from .costmap import Costmap
from .landmarks import Landmarks
from .registry import planner_spec, planner_specs
from .result import PlanResult

__all__ = ["THESIS_VARIANT", "PlannerRow", "RowTimes", "planner_rows", "scipy_field",
           "time_row"]

Pair = tuple[tuple[int, int], tuple[int, int]]


@dataclass(frozen=True)
class PlannerRow:
    """A row of a planner benchmark: a registered planner run with fixed options.

    ``key`` names the row (a planner's name, or ``"mlb_astar[thesis]"``); it is also the
    key of :data:`planners.pictures.PLANNER_COLOURS`.
    """

    key: str
    label: str
    planner: str
    options: tuple[tuple[str, Any], ...] = ()

    @property
    def uses_landmarks(self) -> bool:
        """The row's planner reads landmark tables (the default ones, or a variant's own)."""
        return planner_spec(self.planner).needs_landmarks

    def run(self, costmap: Costmap, start: tuple[int, int], goal: tuple[int, int], *,
            cost_model: CostModel | str | None = None,
            landmarks: Landmarks | None = None) -> PlanResult:
        """One plan; ``landmarks`` go to a planner that needs them (ignored otherwise)."""
        options = dict(self.options)
        if landmarks is not None and self.uses_landmarks and "variant" not in options:
            options["landmarks"] = landmarks
        if cost_model is not None:
            options["cost_model"] = cost_model
        fn = planner_spec(self.planner, incremental=False).function
        return fn(costmap, start, goal, **options)


#: MLB A* as the thesis published it (not optimal; its own corner-and-centre landmarks).
THESIS_VARIANT = PlannerRow("mlb_astar[thesis]", "MLB A* (thesis)", "mlb_astar",
                            (("variant", "thesis"),))


def planner_rows() -> tuple[PlannerRow, ...]:
    """Every registered planner that plans once (registry order), then the thesis variant."""
    return (*(PlannerRow(s.name, s.label, s.name) for s in planner_specs(incremental=False)),
            THESIS_VARIANT)


@dataclass(frozen=True)
class RowTimes:
    """A row on some pairs: median ``seconds`` of each pair over the repeats, its
    ``expansions`` and ``costs``, and the last result of each pair."""

    seconds: NDArray[np.float64]
    expansions: NDArray[np.int64]
    costs: NDArray[np.float64]
    results: tuple[PlanResult, ...]


def time_row(row: PlannerRow, costmap: Costmap, pairs: Sequence[Pair], repeats: int, *,
             cost_model: CostModel | str | None = None,
             landmarks: Landmarks | None = None) -> RowTimes:
    """Run ``row`` ``repeats`` times on each pair; the planner's own ``seconds`` (search
    and smoothing, no preprocessing) are the times."""
    if repeats < 1:
        raise ValueError(f"repeats must be >= 1, got {repeats}")
    times, expansions, costs, results = [], [], [], []
    for s, g in pairs:
        ts = []
        for _ in range(repeats):
            r = row.run(costmap, s, g, cost_model=cost_model, landmarks=landmarks)
            ts.append(r.seconds)
        times.append(float(np.median(ts)))
        expansions.append(r.expansions)
        costs.append(r.cost)
        results.append(r)
    return RowTimes(np.array(times), np.array(expansions, dtype=np.int64), np.array(costs),
                    tuple(results))


def scipy_field(csr: Any, source: tuple[int, int], width: int, repeats: int
                ) -> tuple[float, NDArray[np.float64]]:
    """Median seconds of scipy's single-source Dijkstra from cell ``source`` on ``csr``
    (of :func:`planners.to_csgraph`, ``width`` columns), and its distance table."""
    from scipy.sparse.csgraph import dijkstra

    if repeats < 1:
        raise ValueError(f"repeats must be >= 1, got {repeats}")
    ts = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        d = dijkstra(csr, indices=source[0] * width + source[1])
        ts.append(time.perf_counter() - t0)
    return float(np.median(ts)), d
