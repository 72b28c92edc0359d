"""What the env and a coordinator exchange: the map, the directives, the protocol."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from planners import Costmap

from .errors import CoordinationError

__all__ = ["Coordinator", "Directives", "FleetMap"]


@dataclass(frozen=True)
class FleetMap:
    """The floor a fleet shares.

    Attributes
    ----------
    blocked : ndarray of bool, shape (H, W)
        Fine grid, True = obstacle (not inflated); row 0 is the lowest y.
    resolution : float
        Metres per fine cell.
    origin : tuple of float
        World ``(x, y)`` [m] of the outer corner of fine cell ``(0, 0)``.
    robot_radius : float
        [m].
    costmap : planners.Costmap, optional
        The env's planning costmap (unused by ``"mapf"``, whose distances are on the
        coarse graph).
    """

    blocked: NDArray[np.bool_]
    resolution: float
    origin: tuple[float, float]
    robot_radius: float
    costmap: Costmap | None = None

    def __post_init__(self) -> None:
        b = np.asarray(self.blocked)
        if b.ndim != 2 or b.shape[0] < 1 or b.shape[1] < 1 or b.dtype != np.bool_:
            raise CoordinationError(
                f"FleetMap.blocked must be a non-empty 2-D bool array, got shape "
                f"{b.shape} and dtype {b.dtype}")
        for name in ("resolution", "robot_radius"):
            v = getattr(self, name)
            if isinstance(v, bool) or not np.isfinite(v) or v <= 0:
                raise CoordinationError(f"FleetMap.{name} must be a finite number > 0, "
                                        f"got {v!r}")
        o = np.asarray(self.origin, dtype=float)
        if o.shape != (2,) or not np.isfinite(o).all():
            raise CoordinationError(f"FleetMap.origin must be a finite (x, y), got "
                                    f"{self.origin!r}")


@dataclass(frozen=True)
class Directives:
    """What each robot may do now.

    Attributes
    ----------
    waypoints : list of ndarray of float64, shape (k, 2)
        Per robot, world ``(x, y)`` [m] it may drive through now (released by the
        dependency graph), in order. For ``"mapf"`` the first one is the centre of the
        coarse cell the robot is in; one waypoint means "stay at (near) it". Empty
        ``(0, 2)``: stay where you are.
    hold : ndarray of bool, shape (N,)
        True: stop (nothing beyond the robot's cell is released).
    waiting_for : ndarray of int64, shape (N,)
        The robot it waits for, -1 if none (for rendering).
    planning_ms : float
        Wall time [ms] spent planning in this update.
    """

    waypoints: list[NDArray[np.float64]]
    hold: NDArray[np.bool_]
    waiting_for: NDArray[np.int64]
    planning_ms: float


@runtime_checkable
class Coordinator(Protocol):
    """A fleet coordinator: the env calls ``reset`` once per episode, ``set_goal`` when a
    robot's task changes and ``update`` once per env step."""

    name: str

    def reset(self, fleet_map: FleetMap, positions: NDArray[np.float64],
              rng: np.random.Generator) -> None: ...

    def set_goal(self, robot: int, goal: NDArray[np.float64] | None) -> None: ...

    def update(self, positions: NDArray[np.float64], t: float) -> Directives: ...

    def prepare(self, fleet_map: FleetMap) -> object: ...

    def cell_of(self, position: NDArray[np.float64]) -> tuple[int, int] | None: ...

    def snap(self, position: NDArray[np.float64]) -> NDArray[np.float64]: ...
