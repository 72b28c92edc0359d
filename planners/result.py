"""The frozen result every planner returns."""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np
from numpy.typing import NDArray

from .coords import cell_to_world

__all__ = ["PlanResult"]


def polyline_length(cells: NDArray[np.int64]) -> float:
    """Euclidean length [cells] of a polyline of (row, col) points."""
    if len(cells) < 2:
        return 0.0
    d = np.diff(cells.astype(np.float64), axis=0)
    return float(np.hypot(d[:, 0], d[:, 1]).sum())


@dataclass(frozen=True)
class PlanResult:
    """What a planner found.

    Attributes
    ----------
    planner : str
        Name of the planner (``"mlb_astar"``, ``"mlb_astar[thesis]"``, ...).
    path : ndarray of int64, shape (N, 2)
        8-connected cells ``(row, col)`` from start to goal, both included.
    waypoints : ndarray of int64, shape (M, 2)
        The path after line-of-sight smoothing (a subset of ``path``, same ends).
    cost : float
        Sum of the cost model's edge weights along ``path``.
    length : float
        Length of ``path`` [m].
    max_cost : int
        Highest cell cost (uint8 value) on ``path``.
    expansions : int
        Nodes expanded by the search (both directions for bidirectional planners).
    seconds : float
        Wall time of the search and path extraction [s], excluding preprocessing and
        smoothing: the query time the benchmarks report.
    smoothing_seconds : float
        Wall time of the line-of-sight smoothing [s].
    preprocessing_seconds : float
        Time spent in this call building landmark tables or the graph [s] (0 when cached).
    resolution : float
        Cell size [m/cell] of the costmap.
    origin : tuple of float
        World position [m] of the costmap's cell (0, 0) lower-left corner.
    searched : ndarray of bool, shape (H, W), or None
        With ``record_search=True``: the cells the search labelled (both directions).
    """

    planner: str
    path: NDArray[np.int64]
    waypoints: NDArray[np.int64]
    cost: float
    length: float
    max_cost: int
    expansions: int
    seconds: float
    smoothing_seconds: float
    preprocessing_seconds: float
    resolution: float
    origin: tuple[float, float]
    searched: NDArray[np.bool_] | None = None

    def __post_init__(self) -> None:
        for name in ("path", "waypoints"):
            a = np.array(getattr(self, name), dtype=np.int64)
            a.flags.writeable = False
            object.__setattr__(self, name, a)

    @classmethod
    def owning(cls, **fields_: object) -> PlanResult:
        """A result that takes ``path`` and ``waypoints`` as they are (int64 arrays nobody
        else holds, as the planners make them) and only marks them read-only, where
        the constructor copies them."""
        fields_.setdefault("searched", None)
        if fields_.keys() != _FIELDS:
            raise TypeError(f"PlanResult.owning needs exactly the fields {sorted(_FIELDS)}")
        fields_["path"].setflags(write=False)  # type: ignore[attr-defined]
        fields_["waypoints"].setflags(write=False)  # type: ignore[attr-defined]
        result = cls.__new__(cls)
        result.__dict__.update(fields_)  # frozen: the fields are set once, here
        return result

    def __reduce__(self) -> tuple:
        # Rebuild through __init__, so an unpickled result's arrays are read-only again.
        return (type(self), tuple(getattr(self, f.name) for f in fields(self)))

    @property
    def path_xy(self) -> NDArray[np.float64]:
        """Path cell centres in the world, (N, 2) of (x, y) [m]."""
        return cell_to_world(self.path, self.resolution, self.origin)

    @property
    def waypoints_xy(self) -> NDArray[np.float64]:
        """Waypoints in the world, (M, 2) of (x, y) [m]."""
        return cell_to_world(self.waypoints, self.resolution, self.origin)

    @property
    def waypoints_length(self) -> float:
        """Length of the smoothed polyline [m]; never more than ``length``."""
        return polyline_length(self.waypoints) * self.resolution


_FIELDS = frozenset(f.name for f in fields(PlanResult))
