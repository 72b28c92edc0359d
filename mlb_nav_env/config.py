"""The environment's configuration: one frozen dataclass, every number with its unit."""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, fields
from enum import Enum
from typing import Any

import numpy as np

import planners
import warehouses
from planners.validation import number

__all__ = ["MAP_KNOWLEDGE", "EnvConfig", "MapKnowledge", "ObservationMode"]


class ObservationMode(str, Enum):
    """How observations are packed: one flat ``Box`` or a ``Dict`` of named ``Box`` parts."""

    FLAT = "flat"
    DICT = "dict"


class MapKnowledge(str, Enum):
    """What the robot's planner knows of the map (a ``str`` enum: the plain strings work)."""

    FULL = "full"  # the whole map, the pallets and the moving agents
    STATIC_ONLY = "static_only"  # the static map and the pallets, not the agents
    PARTIAL = "partial"  # neither object areas nor pallets nor agents, until the lidar sees them


def _count(name: str, v: Any, low: int) -> int:
    if isinstance(v, bool) or not isinstance(v, (int, np.integer)):
        raise ValueError(f"{name} must be an int, got {v!r}")
    if v < low:
        raise ValueError(f"{name} must be >= {low}, got {v}")
    return int(v)


_POSITIVE = (
    "resolution", "dt", "robot_radius", "max_speed", "max_turn_rate", "max_acceleration",
    "max_angular_acceleration", "goal_tolerance", "waypoint_spacing", "lidar_range",
    "lidar_fov", "goal_range", "cross_track_range", "replan_horizon",
)
_NON_NEGATIVE = (
    "inflation_radius", "smoothing_threshold", "min_goal_distance",
    "progress_reward", "cross_track_penalty", "time_penalty", "goal_reward", "collision_penalty",
    "replan_period", "obstacle_margin", "mark_persistence", "recovery_timeout",
)
#: Values of ``map_knowledge`` (of :class:`MapKnowledge`).
MAP_KNOWLEDGE = tuple(k.value for k in MapKnowledge)


@dataclass(frozen=True)
class EnvConfig:
    """Every argument of ``MLBWarehouse-v0``; pass them to ``gymnasium.make`` by name.

    See :class:`mlb_nav_env.MLBWarehouseEnv` for what each one does; units are in brackets.

    Examples
    --------
    >>> cfg = EnvConfig(layout="thesis", n_rays=32)
    >>> cfg.n_rays, cfg.inscribed_radius
    (32, 0.5)
    """

    # The map and the planner.
    layout: Any = "random"  # name | warehouses.Layout | planners.Costmap | path to a ROS YAML
    layout_seed: int = 0  # seeds the pool of random layouts
    layout_pool_size: int = 8  # [layouts] random layouts drawn from at each reset
    layout_params: Mapping[str, Any] | None = None  # forwarded to warehouses.generate
    resolution: float = 0.1  # [m/cell] of the costmap, occupancy grid, lidar and collision
    inflation_radius: float = 0.75  # [m] graded (thesis) band around obstacles
    path_margin: float | None = None  # [m] inscribed band = robot_radius + path_margin;
    #                                   None: 2 * resolution
    planner: str = "mlb_astar"  # a registered planner's name (planners.planner_names())
    smoothing_threshold: float = 0.0  # theta of the planner's line-of-sight smoothing
    min_goal_distance: float = 5.0  # [m] straight-line start-goal distance
    # The robot (a unicycle disc).
    dt: float = 0.1  # [s] control period
    robot_radius: float = 0.3  # [m]
    max_speed: float = 1.2  # [m/s] forward speed range is [0, max_speed]
    max_turn_rate: float = 1.5  # [rad/s] turn rate range is [-max_turn_rate, max_turn_rate]
    max_acceleration: float = 1.0  # [m/s^2]
    max_angular_acceleration: float = 4.0  # [rad/s^2]
    goal_tolerance: float = 0.3  # [m] centre-to-goal distance that counts as arrived
    # Observation.
    n_waypoints: int = 8  # K look-ahead points on the reference path
    waypoint_spacing: float = 0.5  # [m] of arc length between look-ahead points
    n_rays: int = 16  # N lidar rays
    lidar_range: float = 4.0  # [m]
    lidar_fov: float = 2.0 * math.pi  # [rad] rays spread evenly, the first straight ahead
    goal_range: float = 60.0  # [m] goal vector normaliser
    cross_track_range: float = 2.0  # [m] cross-track error normaliser and penalty cap
    observation: ObservationMode | str = ObservationMode.FLAT
    # Reward.
    progress_reward: float = 1.0  # per metre of arc length gained
    cross_track_penalty: float = 0.1  # per metre of cross-track error (capped), per step
    time_penalty: float = 0.01  # per step
    goal_reward: float = 10.0  # once, on arrival
    collision_penalty: float = 10.0  # once, on collision
    # Dynamic, partially known warehouses (all off by default; MLBWarehouseDynamic-v0).
    dynamic_obstacles: int = 0  # [agents] moving people and forklifts
    pallets: int = 0  # pallets placed at reset, half of them on the robot's planned path
    map_knowledge: MapKnowledge | str = MapKnowledge.FULL  # "full" | "static_only" | "partial"
    replanning: bool = False  # replan on the local costmap (blocked path, replan_period)
    replan_period: float = 1.0  # [s] between periodic replans; 0: only when blocked
    replan_horizon: float = 5.0  # [m] of path ahead checked for new obstacles
    # Periodic replans only when the path ahead is blocked or a cell that opened since the
    # last plan could give a cheaper path (False: whenever the map changed).
    replan_check: bool = False
    obstacle_margin: float = 0.2  # [m] kept beyond the inscribed radius from added obstacles
    mark_persistence: float = 5.0  # [s] a lidar mark unseen this long is cleared; 0: never
    recovery: bool = True  # with replanning: clear, rotate, back up, wait when stuck
    recovery_timeout: float = 5.0  # [s] without progress (or failing replans) before one
    # Rendering.
    render_size: tuple[int, int] = (1000, 600)  # [px] (width, height) of a frame

    def __post_init__(self) -> None:
        for name in _POSITIVE:
            object.__setattr__(self, name, number(name, getattr(self, name), low=0, strict=True))
        for name in _NON_NEGATIVE:
            object.__setattr__(self, name, number(name, getattr(self, name), low=0))
        if self.path_margin is not None:
            object.__setattr__(self, "path_margin", number("path_margin", self.path_margin, low=0))
        object.__setattr__(self, "layout_seed", _count("layout_seed", self.layout_seed, 0))
        for name, low in (("layout_pool_size", 1), ("n_waypoints", 1), ("n_rays", 1),
                          ("dynamic_obstacles", 0), ("pallets", 0)):
            object.__setattr__(self, name, _count(name, getattr(self, name), low))
        try:
            knowledge = MapKnowledge(self.map_knowledge)
        except ValueError:
            raise ValueError(
                f"map_knowledge must be one of {MAP_KNOWLEDGE}, got {self.map_knowledge!r}"
            ) from None
        object.__setattr__(self, "map_knowledge", knowledge)
        if not isinstance(self.replanning, (bool, np.bool_)):
            raise ValueError(f"replanning must be True or False, got {self.replanning!r}")
        object.__setattr__(self, "replanning", bool(self.replanning))
        for name in ("recovery", "replan_check"):
            flag = getattr(self, name)
            if not isinstance(flag, (bool, np.bool_)):
                raise ValueError(f"{name} must be True or False, got {flag!r}")
            object.__setattr__(self, name, bool(flag))
        if self.lidar_fov > 2.0 * math.pi + 1e-9:
            raise ValueError(f"lidar_fov must be <= 2 pi rad, got {self.lidar_fov!r}")
        planners.planner_spec(self.planner)  # raises for an unknown planner
        try:
            mode = ObservationMode(self.observation)
        except ValueError:
            raise ValueError(
                f"observation must be 'flat' or 'dict', got {self.observation!r}"
            ) from None
        object.__setattr__(self, "observation", mode)
        if self.layout_params is not None and not isinstance(self.layout_params, Mapping):
            raise ValueError(f"layout_params must be a mapping, got {self.layout_params!r}")
        layout = self.layout
        if isinstance(layout, os.PathLike):
            layout = os.fspath(layout)
            object.__setattr__(self, "layout", layout)
        if isinstance(layout, str) and not layout:
            raise ValueError("layout must not be an empty string")
        size = tuple(self.render_size)
        if len(size) != 2 or not all(isinstance(v, (int, np.integer)) and v >= 16 for v in size):
            raise ValueError(f"render_size must be (width, height) of ints >= 16 px, got {size!r}")
        object.__setattr__(self, "render_size", (int(size[0]), int(size[1])))
        if self.robot_radius < self.resolution:
            raise ValueError(
                f"robot_radius {self.robot_radius} m is below the grid resolution "
                f"{self.resolution} m; use a finer resolution"
            )
        self._check_grid_size()

    def _check_grid_size(self) -> None:
        """A generated floor's grid at ``resolution`` within warehouses' cell limit, checked
        here rather than at the first reset (a loaded map or costmap brings its own grid)."""
        layout = self.layout
        if isinstance(layout, warehouses.Layout):
            width, height = layout.width, layout.height
        elif isinstance(layout, str) and layout in warehouses.LAYOUT_NAMES:
            params = dict(self.layout_params or {})
            if "width" in params and "height" in params:
                width, height = params["width"], params["height"]
            else:
                floor = warehouses.generate(layout, seed=0, **params)
                width, height = floor.width, floor.height
        else:
            return
        warehouses.grid_shape(width, height, self.resolution)  # raises past the limit

    @property
    def navigated(self) -> bool:
        """True when plans come from the navigation stack (:class:`~mlb_nav_env.navigation.
        Navigator`) on the robot's own map: with replanning, moving agents, pallets,
        less than full knowledge or D* Lite. False: one plan per reset on the scene."""
        return bool(self.replanning or self.dynamic_obstacles or self.pallets
                    or self.map_knowledge is not MapKnowledge.FULL
                    or self.planner_spec.incremental is not None)

    @property
    def planner_spec(self) -> planners.PlannerSpec:
        """The registry's spec of :attr:`planner`."""
        return planners.planner_spec(self.planner)

    @property
    def inscribed_radius(self) -> float:
        """Cells whose centre lies within this distance [m] of an obstacle cell's centre are
        impassable for the planner (Nav2's inscribed cost, 253): the robot's radius plus
        ``path_margin`` (default two cells), which covers the discretisation of the grid
        (see ``MLBWarehouseEnv``). At ``resolution``; see :meth:`inscribed_radius_at`."""
        return self.inscribed_radius_at(self.resolution)

    def inscribed_radius_at(self, resolution: float) -> float:
        """:attr:`inscribed_radius` on a grid of ``resolution`` [m/cell] (a loaded map's)."""
        margin = 2.0 * resolution if self.path_margin is None else self.path_margin
        return self.robot_radius + margin

    @property
    def inflation_cells(self) -> int:
        """The thesis's inflation radius [cells]: ``inflation_radius / resolution``, rounded."""
        return self.inflation_cells_at(self.resolution)

    def inflation_cells_at(self, resolution: float) -> int:
        """:attr:`inflation_cells` on a grid of ``resolution`` [m/cell]."""
        return round(self.inflation_radius / resolution)

    def inflation_at(self, resolution: float) -> planners.ThesisInflation:
        """The thesis inflation the environment gives a grid of ``resolution`` [m/cell]:
        :meth:`inflation_cells_at` cells and :meth:`inscribed_radius_at` metres (the one
        place the config becomes a costmap's inflation)."""
        return planners.ThesisInflation(self.inflation_cells_at(resolution),
                                        self.inscribed_radius_at(resolution))

    @classmethod
    def field_names(cls) -> tuple[str, ...]:
        """The names ``gymnasium.make`` accepts as keyword arguments."""
        return tuple(f.name for f in fields(cls) if f.init)

    @classmethod
    def from_kwargs(cls, config: EnvConfig | None = None, **overrides: Any) -> EnvConfig:
        """``config`` (default: the defaults) with ``overrides`` replacing fields by name."""
        if config is not None and not isinstance(config, EnvConfig):
            raise TypeError(f"config must be an EnvConfig, got {type(config).__name__}")
        unknown = sorted(set(overrides) - set(cls.field_names()))
        if unknown:
            raise TypeError(
                f"unknown argument(s) {', '.join(unknown)} for MLBWarehouse-v0; "
                f"valid: {', '.join(cls.field_names())}"
            )
        base = config if config is not None else cls()
        if not overrides:
            return base
        values = {name: getattr(base, name) for name in cls.field_names()}
        values.update(overrides)
        return cls(**values)
