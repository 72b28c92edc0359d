"""What the robot knows of an episode's map, by ``map_knowledge``, and the true map.

- ``"full"``: the whole map, the pallets of the episode and the moving agents;
- ``"static_only"``: the static map and the pallets, not the agents;
- ``"partial"``: the static map without its object areas (staging areas of small
  packages) and without the pallets; the lidar finds them.

The robot's landmark tables are built once per scene on its *floor* map (the static map,
or the static map without object areas), as rise-proof tables
(:class:`planners.Replanner`, ``tables="rise_proof"``): whatever the robot then adds to
its map only raises costs, so the tables stay admissible through every episode.
"""

from __future__ import annotations

import weakref
from dataclasses import replace
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage

import planners
import warehouses

from .scenes import Scene, clearance_field

__all__ = [
    "connected", "episode_grids", "floor_map", "floor_tables", "inflation_of", "known_occupancy",
]

_FLOORS: weakref.WeakKeyDictionary[Scene, dict[Any, planners.Costmap]] = (
    weakref.WeakKeyDictionary()
)
_TABLES: weakref.WeakKeyDictionary[planners.Costmap, planners.Landmarks] = (
    weakref.WeakKeyDictionary()
)


def inflation_of(scene: Scene, config: Any) -> planners.ThesisInflation:
    """The thesis inflation the environment gives ``scene`` (at the scene's resolution)."""
    res = scene.resolution
    return planners.ThesisInflation(config.inflation_cells_at(res),
                                    config.inscribed_radius_at(res))


def floor_map(scene: Scene, knowledge: str, config: Any) -> planners.Costmap:
    """The costmap under everything the robot may know: the scene's costmap, or for
    ``"partial"`` that of its layout without object areas (cached per scene)."""
    if knowledge != "partial" or scene.layout is None:
        return scene.costmap
    shelves = tuple(s for s in scene.layout.shelves
                    if s.kind is not warehouses.ShelfKind.OBJECT_AREA)
    if len(shelves) == len(scene.layout.shelves):
        return scene.costmap
    floors = _FLOORS.setdefault(scene, {})
    if "partial" not in floors:
        layout = replace(scene.layout, shelves=shelves)
        inflation = inflation_of(scene, config)
        floors["partial"] = layout.to_costmap(resolution=scene.resolution,
                                              inflation_radius=inflation.radius,
                                              inscribed_radius=inflation.inscribed_radius)
    return floors["partial"]


def floor_tables(costmap: planners.Costmap) -> planners.Landmarks:
    """Rise-proof landmark tables of ``costmap`` (thesis model), built once and cached."""
    lm = _TABLES.get(costmap)
    if lm is None:
        model = planners.CostModel.thesis().lower_bound()
        lm = planners.Landmarks.build(costmap, model)
        _TABLES[costmap] = lm
    return lm


def known_occupancy(scene: Scene, knowledge: str, floor: planners.Costmap,
                    pallet_cells: NDArray[np.int64]) -> NDArray[np.bool_]:
    """The obstacles the robot knows at reset (True = obstacle)."""
    if knowledge == "partial":
        return np.asarray(floor.costs >= planners.LETHAL).copy()
    known = scene.occupancy.astype(bool)
    known[pallet_cells[:, 0], pallet_cells[:, 1]] = True
    return known


def episode_grids(scene: Scene, pallet_cells: NDArray[np.int64]
                  ) -> tuple[NDArray[np.uint8], NDArray[np.float64]]:
    """The true occupancy (uint8) and clearance [m] of an episode: the scene's with the
    pallets on it (the scene's own arrays when there are none)."""
    if len(pallet_cells) == 0:
        return scene.occupancy, scene.clearance
    occ = np.array(scene.occupancy)
    occ[pallet_cells[:, 0], pallet_cells[:, 1]] = 1
    occ.flags.writeable = False
    clr = clearance_field(occ.astype(bool), scene.resolution)
    clr.flags.writeable = False
    return occ, clr


def connected(clearance: NDArray[np.float64], inscribed_radius: float, resolution: float,
              origin: tuple[float, float], a: NDArray[np.float64],
              b: NDArray[np.float64]) -> bool:
    """Can the robot get from ``a`` to ``b`` ((x, y) [m]) through cells farther than
    ``inscribed_radius`` from every obstacle (8-connected)?"""
    ok = clearance > inscribed_radius + 1e-9
    (ra, ca), (rb, cb) = planners.world_to_cell(np.stack([a, b]), resolution, origin).tolist()
    if not (ok[ra, ca] and ok[rb, cb]):
        return False
    labels, _ = ndimage.label(ok, structure=np.ones((3, 3), bool))
    return bool(labels[ra, ca] == labels[rb, cb])
