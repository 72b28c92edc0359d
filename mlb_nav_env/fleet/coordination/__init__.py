"""Fleet coordination: a coarse grid where robot discs fit, lifelong MAPF on it (PIBT
from :mod:`planners.mapf`), and execution through an action dependency graph, so that
asynchronous, delayed robots never collide nor deadlock.

Pure numpy / numba / scipy; the env calls :func:`make_coordinator` (``"mapf"``).
"""

from .coarse_grid import CoarseGrid, Coverage, build_coarse_grid, coverage
from .errors import CoordinationError
from .interface import Coordinator, Directives, FleetMap
from .mapf import MAPFCoordinator, MAPFOptions
from .oracle import DistanceOracle
from .registry import COORDINATORS, CoordinatorSpec, make_coordinator, register_coordinator

MAPF = register_coordinator(CoordinatorSpec(
    name="mapf", factory=MAPFCoordinator,
    description="lifelong PIBT on a coarse grid, executed through an action dependency "
                "graph (collision- and deadlock-free under delays)"))

__all__ = [
    "COORDINATORS",
    "MAPF",
    "CoarseGrid",
    "CoordinationError",
    "Coordinator",
    "CoordinatorSpec",
    "Coverage",
    "Directives",
    "DistanceOracle",
    "FleetMap",
    "MAPFCoordinator",
    "MAPFOptions",
    "build_coarse_grid",
    "coverage",
    "make_coordinator",
    "register_coordinator",
]
