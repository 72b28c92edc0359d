"""Exact grid path planners on a costmap, built around MLB A* (Multi-Landmark Bidirectional A*).

>>> import numpy as np, planners
>>> cm = planners.Costmap.from_occupancy(np.zeros((20, 20), bool))
>>> planners.plan(cm, (0, 0), (19, 19)).path.shape
(20, 2)
"""

from . import files, kernels, measure, pictures, validation
from .batch import plan_many
from .coords import cell_to_world, world_to_cell
from .cost_model import CostModel
from .costmap import (
    FREE,
    INSCRIBED,
    LETHAL,
    UNKNOWN,
    Costmap,
    Nav2Inflation,
    ThesisInflation,
    cost_name,
)
from .dstar_lite import DStarLite, dstar_lite
from .errors import CostmapError, InvalidCellError, LandmarkError, NoPathError, PlanningError
from .graphs import distance_field, to_csgraph
from .landmarks import STRATEGIES as LANDMARK_STRATEGIES
from .landmarks import Landmarks
from .local_costmap import Band, LocalCostmap
from .planning import (
    active_search_stages,
    astar,
    bidirectional_astar,
    default_landmarks,
    dijkstra,
    landmark_default,
    mlb_astar,
    plan,
    search_stages,
)
from .registry import (
    DEFAULT_PLANNER,
    PLANNERS,
    Heuristic,
    PlannerSpec,
    Search,
    planner_names,
    planner_spec,
    planner_specs,
    register_planner,
    unregister_planner,
)
from .replanning import TABLES, Replanner, Tables
from .result import PlanResult
from .smoothing import smooth_path

__all__ = [
    "DEFAULT_PLANNER",
    "FREE",
    "INSCRIBED",
    "LANDMARK_STRATEGIES",
    "LETHAL",
    "PLANNERS",
    "TABLES",
    "UNKNOWN",
    "Band",
    "CostModel",
    "Costmap",
    "CostmapError",
    "DStarLite",
    "Heuristic",
    "InvalidCellError",
    "LandmarkError",
    "Landmarks",
    "LocalCostmap",
    "Nav2Inflation",
    "NoPathError",
    "PlanResult",
    "PlannerSpec",
    "PlanningError",
    "Replanner",
    "Search",
    "Tables",
    "ThesisInflation",
    "active_search_stages",
    "astar",
    "bidirectional_astar",
    "cell_to_world",
    "cost_name",
    "default_landmarks",
    "dijkstra",
    "distance_field",
    "dstar_lite",
    "files",
    "kernels",
    "landmark_default",
    "mapf",
    "measure",
    "mlb_astar",
    "pictures",
    "plan",
    "plan_many",
    "planner_names",
    "planner_spec",
    "planner_specs",
    "register_planner",
    "search_stages",
    "smooth_path",
    "to_csgraph",
    "unregister_planner",
    "validation",
    "world_to_cell",
]
