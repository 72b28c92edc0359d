"""Warehouses for robot navigation: the thesis's 30 m x 50 m warehouse and its two other
environments, random warehouse layouts, their grids and costmaps, ROS map_server maps and
the Moving AI benchmark's grids and scenarios.

>>> import numpy as np, warehouses
>>> lay = warehouses.generate("thesis")
>>> cm = lay.to_costmap(resolution=0.05, inflation_cells=5)
>>> cm.shape
(600, 1000)
>>> start, goal = warehouses.sample_start_goal(cm, np.random.default_rng(0), min_distance=5.0)
"""

from . import movingai
from .export import ExportedMap, export_layout
from .generators import LAYOUT_NAMES, generate
from .layout import Layout, Place, PlaceKind, Shelf, ShelfKind
from .movingai import MovingAIFormatError, Scenario, read_movingai_map, read_scenarios
from .preview import SHELF_COLORS, render, save_preview
from .raster import grid_shape, shelf_cells
from .rosmap import MapFormatError, RosMap, load_map, load_movingai, save_map
from .sampling import free_regions, sample_start_goal

__all__ = [
    "LAYOUT_NAMES",
    "SHELF_COLORS",
    "ExportedMap",
    "Layout",
    "MapFormatError",
    "MovingAIFormatError",
    "Place",
    "PlaceKind",
    "RosMap",
    "Scenario",
    "Shelf",
    "ShelfKind",
    "export_layout",
    "free_regions",
    "generate",
    "grid_shape",
    "load_map",
    "load_movingai",
    "movingai",
    "read_movingai_map",
    "read_scenarios",
    "render",
    "sample_start_goal",
    "save_map",
    "save_preview",
    "shelf_cells",
]
