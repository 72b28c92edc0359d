"""The reference path of an episode: the planner's smoothed waypoints as a polyline."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

import planners

from .scenes import Scene

__all__ = ["ReferencePath", "plan_reference", "reference_from_result"]


@dataclass(frozen=True, eq=False)
class ReferencePath:
    """The polyline the robot is asked to follow, and how the planner found it.

    Attributes
    ----------
    points : ndarray of float64, shape (M, 2)
        Waypoints ``(x, y)`` [m] from start to goal, M >= 2: the planner's smoothed
        waypoints, with the exact start and goal as first and last points.
    arc : ndarray of float64, shape (M,)
        Arc length [m] of the polyline at each waypoint (``arc[0] == 0``).
    planner : str
        The planner's name.
    planning_time : float
        The planner's search time [s] (wall clock, so it differs between runs).
    preprocessing_time : float
        Time [s] this query spent preparing: building the planner's graph or landmark
        tables the first time, well under a millisecond of look-ups once they are cached.
    expansions : int
        Nodes the planner expanded.
    cost : float
        Planner path cost under the thesis cost model.
    planner_length : float
        Length [m] of the planner's 8-connected cell path (before smoothing).
    """

    points: NDArray[np.float64]
    arc: NDArray[np.float64]
    planner: str
    planning_time: float
    preprocessing_time: float
    expansions: int
    cost: float
    planner_length: float

    @property
    def length(self) -> float:
        """Length [m] of the polyline."""
        return float(self.arc[-1])

    @property
    def goal(self) -> NDArray[np.float64]:
        """Last point ``(x, y)`` [m]."""
        return self.points[-1]


def polyline(points: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """C-contiguous (M >= 2, 2) points and their cumulative arc length [m]."""
    p = np.ascontiguousarray(points, dtype=np.float64).reshape(-1, 2)
    if len(p) == 1:
        p = np.vstack([p, p])
    arc = np.zeros(len(p))
    np.cumsum(np.hypot(*np.diff(p, axis=0).T), out=arc[1:])
    p.flags.writeable = False
    arc.flags.writeable = False
    return p, arc


def plan_reference(
    scene: Scene,
    start: NDArray[np.float64],
    goal: NDArray[np.float64],
    *,
    planner: str = "mlb_astar",
    smoothing_threshold: float = 0.0,
) -> ReferencePath:
    """Plan from ``start`` to ``goal`` (world ``(x, y)`` [m]) on the scene's costmap.

    Raises
    ------
    planners.InvalidCellError
        Start or goal outside the grid or on an impassable cell.
    planners.NoPathError
        No path.

    Examples
    --------
    >>> import numpy as np, planners
    >>> from mlb_nav_env.scenes import scene_from_costmap
    >>> cm = planners.Costmap.from_occupancy(np.zeros((40, 60), bool), resolution=0.1)
    >>> ref = plan_reference(scene_from_costmap(cm, "empty"), np.array([0.55, 0.55]),
    ...                      np.array([5.05, 0.55]))
    >>> round(ref.length, 2), ref.planner
    (4.5, 'mlb_astar')
    """
    result = planners.plan(
        scene.costmap, start, goal, planner=planner, frame="world",
        smoothing_threshold=smoothing_threshold,
    )
    return reference_from_result(result, start, goal)


def reference_from_result(result: planners.PlanResult, start: NDArray[np.float64],
                          goal: NDArray[np.float64],
                          planning_time: float | None = None) -> ReferencePath:
    """The reference path of a planner's result (world frame), from the exact ``start``
    to the exact ``goal`` [m]; ``planning_time`` [s] replaces the result's search time."""
    pts = np.array(result.waypoints_xy, dtype=np.float64)
    if len(pts) == 1:
        pts = np.vstack([pts, pts])
    pts[0] = start
    pts[-1] = goal
    points, arc = polyline(pts)
    return ReferencePath(
        points=points,
        arc=arc,
        planner=result.planner,
        planning_time=float(result.seconds if planning_time is None else planning_time),
        preprocessing_time=float(result.preprocessing_seconds),
        expansions=int(result.expansions),
        cost=float(result.cost),
        planner_length=float(result.length),
    )
