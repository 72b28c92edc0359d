"""What the robot knows of an episode's map, by ``map_knowledge``, and the true map.

- ``"full"``: the whole map, the pallets of the episode and the moving agents;
- ``"static_only"``: the static map and the pallets, not the agents;
- ``"partial"``: the static map without its object areas (staging areas of small
  packages) and without the pallets; the lidar finds them.

The robot's landmark tables are built on its *floor* map, the static map it knows at
reset without the episode's pallets: the scene's map (``"full"``, ``"static_only"``) or
the static map without object areas (``"partial"``), both cached per scene with their
tables, so a reset builds none. They are the exact tables MLB A* uses on that map.
Everything the robot adds on top of the floor (the pallets it knows of, discoveries,
agents) is inflated only out to the inscribed radius (``LocalCostmap(band="inscribed")``):
it makes cells impassable and changes no other cost, so no move ever gets cheaper than
on the floor and the tables stay exact lower bounds through every episode, never rebuilt.
"""

from __future__ import annotations

import math
import weakref
from dataclasses import replace
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage

import planners
import warehouses

from .config import EnvConfig, MapKnowledge
from .scenes import Scene

__all__ = [
    "connected", "episode_grids", "floor_map",
]

_FLOORS: weakref.WeakKeyDictionary[Scene, dict[Any, planners.Costmap]] = (
    weakref.WeakKeyDictionary()
)


def floor_map(scene: Scene, knowledge: MapKnowledge | str, config: EnvConfig,
              pallet_cells: NDArray[np.int64] | None = None) -> planners.Costmap:
    """The static map the robot knows at reset, as a costmap: the scene's with the
    episode's pallets (``"full"``, ``"static_only"``; a new costmap when there are
    pallets), or for ``"partial"`` the scene's layout without object areas (cached per
    scene)."""
    if knowledge is not MapKnowledge.PARTIAL and knowledge != "partial":
        if pallet_cells is None or len(pallet_cells) == 0:
            return scene.costmap
        known = scene.occupancy.astype(bool)
        known[pallet_cells[:, 0], pallet_cells[:, 1]] = True
        return planners.Costmap.from_occupancy(known, resolution=scene.resolution,
                                               origin=scene.origin,
                                               inflation=config.inflation_at(scene.resolution))
    if scene.layout is None:
        return scene.costmap
    shelves = tuple(s for s in scene.layout.shelves
                    if s.kind is not warehouses.ShelfKind.OBJECT_AREA)
    if len(shelves) == len(scene.layout.shelves):
        return scene.costmap
    floors = _FLOORS.setdefault(scene, {})
    if "partial" not in floors:
        layout = replace(scene.layout, shelves=shelves)
        floors["partial"] = layout.to_costmap(resolution=scene.resolution,
                                              inflation=config.inflation_at(scene.resolution))
    return floors["partial"]


def episode_grids(scene: Scene, pallet_cells: NDArray[np.int64]
                  ) -> tuple[NDArray[np.uint8], NDArray[np.float64]]:
    """The true occupancy (uint8) and clearance [m] of an episode: the scene's with the
    pallets on it (the scene's own arrays when there are none)."""
    if len(pallet_cells) == 0:
        return scene.occupancy, scene.clearance
    occ = np.array(scene.occupancy)
    occ[pallet_cells[:, 0], pallet_cells[:, 1]] = 1
    occ.flags.writeable = False
    clr = _with_pallets(scene.clearance, pallet_cells, scene.resolution)
    clr.flags.writeable = False
    return occ, clr


def _with_pallets(clearance: NDArray[np.float64], cells: NDArray[np.int64],
                  resolution: float) -> NDArray[np.float64]:
    """The clearance field with ``cells`` blocked too: min(clearance, distance to the
    nearest of ``cells``). Only cells within the largest clearance of them can change,
    so the distances are computed in that window around them only (the same values as
    :func:`clearance_field` on the whole grid)."""
    h, w = clearance.shape
    m = math.ceil(float(clearance.max()) / resolution) + 1
    r0, c0 = np.maximum(cells.min(axis=0) - m, 0)
    r1, c1 = np.minimum(cells.max(axis=0) + m + 1, (h, w))
    free = np.ones((r1 - r0, c1 - c0), bool)
    free[cells[:, 0] - r0, cells[:, 1] - c0] = False
    d = ndimage.distance_transform_edt(free) * resolution
    out = np.array(clearance)
    np.minimum(out[r0:r1, c0:c1], d, out=out[r0:r1, c0:c1])
    return out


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
