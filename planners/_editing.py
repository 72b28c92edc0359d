"""What the two planners that keep state over a changing map share (private): an editable
copy of the map, the validation of edits, and a costmap view over the live arrays."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _graph
from ._core import Frame
from .coords import world_to_cell
from .cost_model import CostModel
from .costmap import Costmap
from .errors import CostmapError, InvalidCellError


class MapView:
    """What the planners' core reads of a costmap (costs, shape, frame), over live arrays."""

    def __init__(
        self, costs: NDArray[np.uint8], resolution: float, origin: tuple[float, float]
    ) -> None:
        self.costs = costs
        self.resolution = resolution
        self.origin = origin
        self.shape = costs.shape

    def world_to_cell(self, xy: ArrayLike) -> NDArray[np.int64]:
        return world_to_cell(xy, self.resolution, self.origin)


class EditableMap:
    """Base of :class:`~planners.Replanner` and :class:`~planners.DStarLite`: the map as it
    is now, and ``update_cells`` / ``update`` that hand validated edits to ``_apply``."""

    model: CostModel

    def _init_map(self, costmap: Costmap, model: CostModel, frame: Frame = "cell") -> None:
        self.model = model
        self._frame = frame
        self._resolution, self._origin = costmap.resolution, costmap.origin
        self._costs = np.array(costmap.costs)  # our own, mutable copy
        self._map: Costmap | None = costmap
        self._graph = _graph.graph_for(costmap, model).mutable_copy()
        self._view = MapView(self._costs, self._resolution, self._origin)

    @property
    def costmap(self) -> Costmap:
        """The map as it is now (after all updates)."""
        if self._map is None:
            self._map = Costmap(
                self._costs.copy(), resolution=self._resolution, origin=self._origin
            )
        return self._map

    def update_cells(self, cells: ArrayLike, costs: ArrayLike) -> None:
        """Set the uint8 cost of each cell in ``cells`` ((row, col), or (x, y) [m] when the
        object was made with ``frame="world"``) to ``costs`` (one value, or one per cell)."""
        c = np.asarray(cells)
        if c.ndim == 1:
            c = c.reshape(1, -1)
        if c.ndim != 2 or c.shape[1] != 2:
            raise CostmapError(f"cells must be (N, 2), got shape {c.shape}")
        if self._frame == "world":
            c = self._view.world_to_cell(c.astype(np.float64))
        c = c.astype(np.int64)
        h, w = self._graph.shape
        bad = (c[:, 0] < 0) | (c[:, 0] >= h) | (c[:, 1] < 0) | (c[:, 1] >= w)
        if bad.any():
            raise InvalidCellError(
                f"cell {tuple(c[bad][0].tolist())} is outside the {h} x {w} grid"
            )
        v = np.broadcast_to(np.asarray(costs), (len(c),))
        if not np.issubdtype(v.dtype, np.integer) or (v < 0).any() or (v > 255).any():
            raise CostmapError("costs must be integers in 0..255 (uint8)")
        self._edit(c[:, 0] * w + c[:, 1], v.astype(np.uint8))

    def update(self, costmap: Costmap) -> None:
        """Replace the map by ``costmap`` (same shape); only the changed cells are repaired."""
        if not isinstance(costmap, Costmap) or costmap.shape != self._graph.shape:
            raise CostmapError(f"update needs a Costmap of shape {self._graph.shape}")
        new = costmap.costs.ravel()
        flat = np.flatnonzero(new != self._costs.ravel())
        self._edit(flat, new[flat])

    def _edit(self, flat: NDArray[np.int64], values: NDArray[np.uint8]) -> None:
        if len(flat) == 0:
            return
        probe = Costmap(values.reshape(1, -1))
        self._apply(
            flat, values, self.model.cell_values(probe).ravel(), self.model.passable(probe).ravel()
        )
        self._costs.ravel()[flat] = values
        self._map = None

    def _apply(
        self,
        flat: NDArray[np.int64],
        values: NDArray[np.uint8],
        cval: NDArray[np.float64],
        ok: NDArray[np.bool_],
    ) -> None:
        raise NotImplementedError
