"""The fleet's configuration and its registry of coordination modes."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from typing import Any

from planners.validation import number as _number

from ..config import EnvConfig, _count
from .tasks import ASSIGNERS

__all__ = ["COORDINATIONS", "CoordinationSpec", "FleetConfig", "register_coordination"]


@dataclass(frozen=True)
class CoordinationSpec:
    """One way of coordinating the fleet.

    Attributes
    ----------
    name : str
        Its registry name (``coordination=``).
    navigated : bool
        Each robot runs the dynamic env's navigation stack (local costmap, replanning,
        recoveries) and stops for anything its lidar sees in its way.
    coordinator : str or None
        A name for :func:`mlb_nav_env.fleet.coordination.make_coordinator`: the robots
        drive the waypoints it releases and hold where it says; None: each robot plans
        its own MLB A* path.
    lookahead : (float, float)
        The scripted controller's look-ahead bounds [m] (short when the coordinator's
        tracking tolerance must hold).
    rotate_threshold : float
        [rad] heading error above which the scripted controller turns on the spot.
    arrive : float
        [m] from its path's end at which the scripted controller stops.
    corner : float
        [rad] > 0: the scripted controller brakes to rest at every vertex of its path that
        turns more than this, and turns on the spot there (it keeps to the polyline).
    description : str
    """

    name: str
    navigated: bool = False
    coordinator: str | None = None
    lookahead: tuple[float, float] = (0.6, 1.2)
    rotate_threshold: float = 0.9
    arrive: float = 0.15
    corner: float = 0.0
    description: str = ""


#: The coordination modes by name.
COORDINATIONS: dict[str, CoordinationSpec] = {}


def register_coordination(spec: CoordinationSpec) -> CoordinationSpec:
    """Add (or replace) a coordination mode; returns it."""
    if not isinstance(spec, CoordinationSpec):
        raise TypeError(f"expected a CoordinationSpec, got {type(spec).__name__}")
    COORDINATIONS[spec.name] = spec
    return spec


register_coordination(CoordinationSpec(
    "none", description="each robot follows its own MLB A* path; nobody gives way"))
register_coordination(CoordinationSpec(
    "reactive", navigated=True,
    description="the dynamic env's navigation stack per robot: local costmap from the lidar "
                "(other robots included), replanning, recoveries, stopping for what is ahead"))
register_coordination(CoordinationSpec(
    "mapf", coordinator="mapf", lookahead=(0.2, 0.35), rotate_threshold=0.3, arrive=0.02,
    corner=0.2,
    description="lifelong MAPF on a coarse grid executed through an action dependency graph"))


@dataclass(frozen=True)
class FleetConfig:
    """Every argument of the fleet env beyond the single robot's (``env``).

    Examples
    --------
    >>> cfg = FleetConfig(robots=5)
    >>> cfg.robots, cfg.coordination.name, cfg.time_limit
    (5, 'none', 600.0)
    """

    robots: int = 4  # [robots]
    coordination: Any = "none"  # a name of COORDINATIONS, or a CoordinationSpec
    env: EnvConfig = field(default_factory=lambda: EnvConfig(layout="thesis"))
    time_limit: float = 600.0  # [s] simulated; the episode truncates then
    neighbours: int = 4  # k nearest robots in each observation
    neighbour_range: float = 10.0  # [m] normaliser of their relative positions
    drop_slots: int = 3  # drop spots per pick station or dock (beside each other)
    pick_dwell: float = 4.0  # [s] at the pick spot
    drop_dwell: float = 4.0  # [s] at the drop spot
    assignment: str = "greedy"  # "greedy" (nearest first) | "hungarian"
    candidates: int = 8  # nearest open tasks (straight line) planned per idle robot
    open_tasks: int | None = None  # tasks open for assignment at once; None: robots + 4
    collision_pause: float = 2.0  # [s] a robot stops after a contact
    task_reward: float = 10.0  # on delivering (the drop's dwell done)
    pick_reward: float = 2.0  # on the pick's dwell done
    chargers: bool = False  # batteries that drain, and charge tasks at the chargers
    battery_drain: float = 1.0 / 1800.0  # [1/s] of charge while driving (30 min full to 0)
    battery_low: float = 0.2  # below this an idle robot goes charging
    charge_rate: float = 1.0 / 120.0  # [1/s] at a charger
    coordination_options: Mapping[str, Any] | None = None  # forwarded to make_coordinator

    def __post_init__(self) -> None:
        object.__setattr__(self, "robots", _count("robots", self.robots, 1))
        spec = self.coordination
        if not isinstance(spec, CoordinationSpec):
            if spec not in COORDINATIONS:
                raise ValueError(
                    f"unknown coordination {spec!r}; choose one of {sorted(COORDINATIONS)}"
                )
            spec = COORDINATIONS[spec]
        object.__setattr__(self, "coordination", spec)
        if not isinstance(self.env, EnvConfig):
            raise TypeError(f"env must be an EnvConfig, got {type(self.env).__name__}")
        if self.env.pallets:
            raise ValueError("pallets are not supported by the fleet env (use dynamic_obstacles)")
        for name in ("time_limit", "neighbour_range", "battery_drain", "charge_rate"):
            object.__setattr__(self, name, _number(name, getattr(self, name), low=0, strict=True))
        for name in ("pick_dwell", "drop_dwell", "collision_pause", "task_reward",
                     "pick_reward"):
            object.__setattr__(self, name, _number(name, getattr(self, name), low=0))
        low = _number("battery_low", self.battery_low, low=0)
        if low >= 1.0:
            raise ValueError(f"battery_low must be < 1, got {self.battery_low!r}")
        object.__setattr__(self, "neighbours", _count("neighbours", self.neighbours, 0))
        object.__setattr__(self, "candidates", _count("candidates", self.candidates, 1))
        object.__setattr__(self, "drop_slots", _count("drop_slots", self.drop_slots, 1))
        if self.open_tasks is not None:
            object.__setattr__(self, "open_tasks", _count("open_tasks", self.open_tasks, 1))
        if self.assignment not in ASSIGNERS:
            raise ValueError(f"assignment must be one of {ASSIGNERS}, got {self.assignment!r}")
        if not isinstance(self.chargers, bool):
            raise ValueError(f"chargers must be True or False, got {self.chargers!r}")
        if self.coordination_options is not None and not isinstance(
                self.coordination_options, Mapping):
            raise ValueError("coordination_options must be a mapping")

    @property
    def steps(self) -> int:
        """Steps until truncation: ``time_limit / dt``, rounded up."""
        return math.ceil(self.time_limit / self.env.dt - 1e-9)

    @property
    def pool(self) -> int:
        """Open tasks at once."""
        return self.open_tasks if self.open_tasks is not None else self.robots + 4

    @classmethod
    def from_kwargs(cls, **kwargs: Any) -> FleetConfig:
        """Split keyword arguments between this (its field names) and the single robot's
        :class:`EnvConfig` (every other name), e.g. ``robots=10, layout="random",
        dynamic_obstacles=5``; layout defaults to ``"thesis"``."""
        own = {f.name for f in fields(cls)} - {"env"}
        mine = {k: v for k, v in kwargs.items() if k in own}
        rest = {k: v for k, v in kwargs.items() if k not in own}
        env = rest.pop("env", None)
        if env is None:
            rest.setdefault("layout", "thesis")
        env_cfg = EnvConfig.from_kwargs(env, **rest)
        return cls(env=env_cfg, **mine)
