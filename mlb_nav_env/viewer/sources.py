"""What the viewer shows and runs: a map (a generated layout or a ROS map), the planners."""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

import planners
import warehouses
from planners import Costmap
from planners.measure import PlannerRow, planner_rows
from warehouses import ShelfKind, shelf_cells

__all__ = ["PLANNERS", "MapSource", "PlannerChoice", "warm_up"]


#: A tick box of the panel: a planner of the registry and its options (a row of the
#: planner benchmarks; ``key`` is also the key of planners.pictures.PLANNER_COLOURS).
PlannerChoice = PlannerRow

#: The tick boxes: every planner of the registry that plans once (as registered when the
#: viewer is imported), then MLB A* as the thesis published it.
PLANNERS: tuple[PlannerChoice, ...] = planner_rows()

def warm_up() -> None:
    """Run every planner once on a tiny map, so that numba's compiled kernels are loaded
    (tens of ms each on a first call) before the panel times a real query."""
    tiny = Costmap.from_occupancy(np.zeros((8, 8), bool), inflation=None)
    for choice in PLANNERS:
        choice.run(tiny, (0, 0), (7, 7))


@dataclass(frozen=True, eq=False)
class MapSource:
    """A map to view: occupancy and unknown masks (rows along y) in the world.

    ``shelves``: (kind, rows, cols) slices of a generated layout's shelves, for the map
    view's colours (empty for a ROS map).
    """

    name: str
    occupancy: NDArray[np.bool_] = field(repr=False)
    unknown: NDArray[np.bool_] = field(repr=False)
    resolution: float = 0.05  # [m/cell]
    origin: tuple[float, float] = (0.0, 0.0)  # [m]
    shelves: tuple[tuple[ShelfKind, slice, slice], ...] = field(default=(), repr=False)

    @classmethod
    def from_layout(cls, name: str, *, resolution: float = 0.05, seed: int | None = 0
                    ) -> MapSource:
        """A generated warehouse (``warehouses.generate(name, seed=seed)``)."""
        lay = warehouses.generate(name, seed=seed)
        occ = lay.to_occupancy(resolution)
        shelves = tuple((s.kind, *shelf_cells(s, resolution)) for s in lay.shelves)
        return cls(lay.name, occ, np.zeros_like(occ), float(resolution), (0.0, 0.0), shelves)

    @classmethod
    def from_yaml(cls, path: str | os.PathLike[str]) -> MapSource:
        """A ROS map_server map (``warehouses.load_map``)."""
        m = warehouses.load_map(path)
        return cls(Path(path).name, m.occupancy, m.unknown, m.resolution, m.origin[:2])

    @property
    def shape(self) -> tuple[int, int]:
        return self.occupancy.shape  # type: ignore[return-value]

    def costmap(self, radius: int) -> Costmap:
        """The costmap under the thesis's inflation of ``radius`` cells."""
        return Costmap.from_occupancy(
            self.occupancy, resolution=self.resolution, origin=self.origin,
            inflation=planners.ThesisInflation(radius=int(radius)), unknown=self.unknown,
        )
