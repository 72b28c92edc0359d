"""An episode's set-up on the world side: pure functions of (config, scene, rng).

- :func:`sample_trip`: the start, the goal and the reference path of a reset (from the
  reset options, or sampled with the env's generator);
- :func:`dynamic_setup`: the dynamic env's episode on top of a trip: pallets (half on the
  robot's first plan, dropped until the goal stays reachable), the moving agents, the
  episode's true grids and the robot's floor map with its landmark tables.

Nothing here holds state; the env calls them with ``self.np_random`` and keeps the results.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

import planners
import warehouses

from . import knowledge
from .agents import Agents, place_pallets, rect_cells, spawn_agents
from .config import EnvConfig, MapKnowledge
from .reference import ReferencePath, plan_reference
from .scenes import Scene

__all__ = ["SAMPLE_TRIES", "DynamicSetup", "Trip", "dynamic_setup", "sample_trip"]

#: Tries at a connected start and goal before a reset gives up.
SAMPLE_TRIES = 20
_PALLET_CLEARANCE = 0.7  # [m] beyond the robot's radius kept free of pallets at start and goal


@dataclass(frozen=True)
class Trip:
    """Start and goal (x, y) [m] and the reference path planned between them."""

    start: NDArray[np.float64]
    goal: NDArray[np.float64]
    path: ReferencePath

    @property
    def ends(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """(start, goal) as float pairs [m]."""
        return ((float(self.start[0]), float(self.start[1])),
                (float(self.goal[0]), float(self.goal[1])))


@dataclass(frozen=True, eq=False)
class DynamicSetup:
    """The dynamic part of one episode (see :func:`dynamic_setup`).

    Attributes
    ----------
    pallets : tuple of (x, y, w, h)
        The pallets' rectangles [m].
    pallet_cells : ndarray of int64, shape (N, 2)
        (row, col) of the cells they cover.
    grids : (occupancy, clearance)
        The episode's true uint8 occupancy and clearance [m] (the scene's with pallets).
    agents : Agents
        The moving agents at their start poses.
    floor : planners.Costmap
        The robot's floor map (what it knows at reset, without the pallets).
    tables : planners.Landmarks or None
        The floor's default landmark tables, for a planner that needs them.
    tables_seconds : float
        Wall-clock [s] spent getting ``tables`` (0 when cached).
    known_cells : ndarray of int64 or None
        The pallet cells the robot knows of (None with partial knowledge).
    """

    pallets: tuple[tuple[float, float, float, float], ...]
    pallet_cells: NDArray[np.int64]
    grids: tuple[NDArray[np.uint8], NDArray[np.float64]]
    agents: Agents
    floor: planners.Costmap
    tables: planners.Landmarks | None
    tables_seconds: float
    known_cells: NDArray[np.int64] | None


def sample_trip(config: EnvConfig, scene: Scene, rng: np.random.Generator,
                options: Mapping[str, Any], planner: str) -> Trip:
    """The trip of a reset: ``options["query"]`` (a named query of the layout),
    ``options["start"]`` and ``["goal"]`` ((x, y) [m]), or a start and goal sampled with
    ``rng`` (free cells at least ``min_goal_distance`` apart, connected), with the
    reference path of ``planner`` on the scene.

    Raises
    ------
    ValueError
        Bad options.
    planners.NoPathError, planners.InvalidCellError
        A given start and goal that the planner cannot connect.
    RuntimeError
        No connected pair found in :data:`SAMPLE_TRIES` tries.
    """
    if "query" in options:
        if "start" in options or "goal" in options:
            raise ValueError("give either the 'query' option or 'start'/'goal', not both")
        queries = scene.queries
        name = options["query"]
        if name not in queries:
            raise ValueError(
                f"layout {scene.name!r} has no query {name!r}; it has {sorted(queries)}"
            )
        start_xy, goal_xy = queries[name]
        options = {"start": start_xy, "goal": goal_xy}
    if "start" in options or "goal" in options:
        if "start" not in options or "goal" not in options:
            raise ValueError("the reset options 'start' and 'goal' go together")
        start = point("start", options["start"])
        goal = point("goal", options["goal"])
        path = plan_reference(scene, start, goal, planner=planner,
                              smoothing_threshold=config.smoothing_threshold)
        return Trip(start, goal, path)
    for _ in range(SAMPLE_TRIES):
        s, g = warehouses.sample_start_goal(scene.costmap, rng, config.min_goal_distance,
                                            clearance=config.robot_radius)
        start, goal = point("start", s), point("goal", g)
        try:
            path = plan_reference(scene, start, goal, planner=planner,
                                  smoothing_threshold=config.smoothing_threshold)
        except planners.NoPathError:
            continue
        return Trip(start, goal, path)
    raise RuntimeError(
        f"no connected start and goal found on {scene.name!r} in {SAMPLE_TRIES} tries"
    )


def dynamic_setup(config: EnvConfig, scene: Scene, rng: np.random.Generator,
                  trip: Trip) -> DynamicSetup:
    """Pallets, agents, true grids and the robot's floor map of a dynamic episode on
    ``trip`` (whose path, planned on the static scene, places half the pallets).

    Pallets are dropped, last first, until the goal can be reached from the start; the
    agents keep clear of the robot's start and the pallets. Draws from ``rng`` in this
    order: pallets, then agents.
    """
    radius = config.robot_radius
    ends = trip.ends
    pallets = place_pallets(scene, config.pallets, rng, trip.path.points, keep_clear=ends,
                            clearance=radius + _PALLET_CLEARANCE)
    inscribed = config.inscribed_radius_at(scene.resolution)
    while True:  # drop pallets until the goal can be reached
        cells = [rect_cells(p, scene.resolution, scene.origin, scene.occupancy.shape)
                 for p in pallets]
        pallet_cells = np.concatenate(cells) if cells else np.zeros((0, 2), np.int64)
        grids = knowledge.episode_grids(scene, pallet_cells)
        if not pallets or knowledge.connected(grids[1], inscribed, scene.resolution,
                                              scene.origin, trip.start, trip.goal):
            break
        pallets = pallets[:-1]
    agents = (spawn_agents(scene, config.dynamic_obstacles, rng,
                           robot=(ends[0][0], ends[0][1], radius), pallets=pallets)
              if config.dynamic_obstacles else Agents.none())
    floor = knowledge.floor_map(scene, config.map_knowledge, config)
    t0 = time.perf_counter()
    tables = planners.default_landmarks(floor) if config.planner_spec.needs_landmarks else None
    seconds = time.perf_counter() - t0
    known = pallet_cells if config.map_knowledge is not MapKnowledge.PARTIAL else None
    return DynamicSetup(tuple(pallets), pallet_cells, grids, agents, floor, tables, seconds,
                        known)


def short(value: Any, limit: int = 60) -> str:
    """``repr(value)`` cut to ``limit`` characters, for error messages."""
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def point(name: str, value: Any) -> NDArray[np.float64]:
    """``value`` as a finite (x, y) [m] float64 pair, or a ValueError naming ``name``."""
    if np.asarray(value).dtype.kind not in "iuf":  # no complex, text or bool points
        raise ValueError(f"{name} must be (x, y) in metres, got {short(value)}")
    try:
        p = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be (x, y) in metres, got {short(value)}") from None
    if p.shape != (2,) or not np.all(np.isfinite(p)):
        raise ValueError(f"{name} must be a finite (x, y) in metres, got {value!r}")
    return p


def random_heading(rng: np.random.Generator) -> float:
    """A heading uniform in [-pi, pi) [rad]."""
    return float(rng.uniform(-math.pi, math.pi))
