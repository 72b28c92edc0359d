"""The robot's map knowledge: a local costmap the lidar updates, and replanning on it.

:class:`LocalCostmap` starts from the occupancy the robot knows (the static map, or less).
Each lidar scan marks the cells its rays hit as obstacles and clears the discovered
obstacles its rays pass through (the known static map is never cleared). Only the window
around the changed cells is inflated again, with the planner's inflation, so the costs
always equal those of ``planners.Costmap.from_occupancy`` on the whole current occupancy.
Every change is handed to a :class:`planners.Replanner`, which keeps MLB A*'s landmark
tables while no move gets cheaper. Pure numpy; no pygame, no env.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

import planners
from planners.costmap import inflate

__all__ = ["LocalCostmap"]


class LocalCostmap:
    """A costmap the lidar keeps up to date, with a replanner on it.

    Parameters
    ----------
    known : ndarray of bool, shape (H, W)
        Occupancy the robot knows at the start (True = obstacle). Never cleared.
    resolution : float
        [m/cell].
    origin : tuple of float
        World position [m] of cell (0, 0)'s lower-left corner.
    inflation : planners.ThesisInflation
        The planner's inflation (radius [cells], inscribed radius [m]).
    cost_model : planners.CostModel, optional
        Default ``CostModel.thesis()``.

    Examples
    --------
    >>> import numpy as np, planners
    >>> known = np.zeros((40, 60), bool)
    >>> lc = LocalCostmap(known, 0.1, (0.0, 0.0), planners.ThesisInflation(3, 0.2))
    >>> lc.observe((1.0, 2.0, 0.0), ranges=[2.0], angles=[0.0], max_range=4.0)   # a hit at x = 3 m
    1
    >>> bool(lc.occupancy[20, 30]), int(lc.costmap.costs[20, 30])
    (True, 254)
    """

    def __init__(
        self,
        known: ArrayLike,
        resolution: float,
        origin: tuple[float, float],
        inflation: planners.ThesisInflation,
        *,
        cost_model: planners.CostModel | None = None,
    ) -> None:
        self.known = np.array(known, dtype=bool)
        self.known.flags.writeable = False
        self.occupancy = self.known.copy()
        self.resolution = float(resolution)
        self.origin = (float(origin[0]), float(origin[1]))
        self.inflation = inflation
        cm = planners.Costmap.from_occupancy(self.occupancy, resolution=self.resolution,
                                             origin=self.origin, inflation=inflation)
        self._costs = np.array(cm.costs)
        self.replanner = planners.Replanner(cm, cost_model=cost_model)
        reach_cells = max(float(inflation.radius), inflation.inscribed_radius / self.resolution)
        self._reach = math.ceil(reach_cells) + 1

    @property
    def costmap(self) -> planners.Costmap:
        """The costmap as it is now."""
        return self.replanner.costmap

    def observe(self, pose: ArrayLike, ranges: ArrayLike, angles: ArrayLike,
                max_range: float) -> int:
        """Fold one lidar scan in; return the number of cells whose occupancy changed.

        Parameters
        ----------
        pose : (x, y, heading)
            Robot pose [m, m, rad].
        ranges : array_like of float, shape (N,)
            Measured range of each ray [m]; ``>= max_range`` means no hit.
        angles : array_like of float, shape (N,)
            Ray angles relative to the heading [rad].
        max_range : float
            Lidar range [m].
        """
        x, y, th = (float(v) for v in np.asarray(pose, dtype=np.float64).reshape(3))
        r = np.asarray(ranges, dtype=np.float64).ravel()
        a = np.asarray(angles, dtype=np.float64).ravel() + th
        if r.shape != a.shape:
            raise ValueError(f"ranges {r.shape} and angles {a.shape} differ in length")
        if not (np.all(np.isfinite(r)) and np.isfinite(max_range) and max_range > 0):
            raise ValueError("ranges and max_range must be finite, max_range > 0")
        h, w = self.occupancy.shape
        dx, dy = np.cos(a), np.sin(a)
        # Free: points every half cell along each ray, short of the hit by half a cell.
        step = 0.5 * self.resolution
        reach = np.minimum(r, max_range) - step
        n = int(max(0.0, reach.max()) / step) + 1
        t = np.arange(n) * step
        ok = t[None, :] <= reach[:, None]
        fx = x + dx[:, None] * t[None, :]
        fy = y + dy[:, None] * t[None, :]
        free = self._cells(fx[ok], fy[ok])
        hits = r < max_range
        hit = self._cells(x + dx[hits] * r[hits], y + dy[hits] * r[hits])
        occ = self.occupancy
        cleared = free[occ[free[:, 0], free[:, 1]] & ~self.known[free[:, 0], free[:, 1]]]
        marked = hit[~occ[hit[:, 0], hit[:, 1]]]
        if len(cleared) == 0 and len(marked) == 0:
            return 0
        occ[cleared[:, 0], cleared[:, 1]] = False
        occ[marked[:, 0], marked[:, 1]] = True
        changed = np.concatenate([cleared, marked])
        self._reinflate(changed, h, w)
        return len(np.unique(changed[:, 0] * w + changed[:, 1]))

    def _cells(self, xs: NDArray[np.float64], ys: NDArray[np.float64]) -> NDArray[np.int64]:
        """Unique in-grid cells (row, col) of world points."""
        h, w = self.occupancy.shape
        rc = planners.world_to_cell(np.stack([xs, ys], axis=-1), self.resolution, self.origin)
        rc = rc.reshape(-1, 2)
        inside = (rc[:, 0] >= 0) & (rc[:, 0] < h) & (rc[:, 1] >= 0) & (rc[:, 1] < w)
        flat = np.unique(rc[inside, 0] * w + rc[inside, 1])  # faster than unique(axis=0)
        return np.stack(np.divmod(flat, w), axis=1)

    def _reinflate(self, changed: NDArray[np.int64], h: int, w: int) -> None:
        """Recompute the costs of the box around ``changed`` from the occupancy around it."""
        k = self._reach
        r0, c0 = changed.min(axis=0) - k
        r1, c1 = changed.max(axis=0) + k + 1
        r0, c0, r1, c1 = max(r0, 0), max(c0, 0), min(r1, h), min(c1, w)
        # The obstacles that decide a box cell's cost lie within k of it.
        pr0, pc0, pr1, pc1 = max(r0 - k, 0), max(c0 - k, 0), min(r1 + k, h), min(c1 + k, w)
        window = inflate(self.occupancy[pr0:pr1, pc0:pc1], self.inflation, self.resolution)
        new = window[r0 - pr0 : r1 - pr0, c0 - pc0 : c1 - pc0]
        old = self._costs[r0:r1, c0:c1]
        dr, dc = np.nonzero(new != old)
        if len(dr) == 0:
            return
        old[dr, dc] = new[dr, dc]
        self.replanner.update_cells(np.stack([dr + r0, dc + c0], axis=1), new[dr, dc])

    def plan(self, start_xy: ArrayLike, goal_xy: ArrayLike,
             planner: str = "mlb_astar") -> planners.PlanResult:
        """Plan on the map as the robot knows it now (start and goal in metres)."""
        return self.replanner.plan(start_xy, goal_xy, planner, frame="world")

    def blocked(self, path: ArrayLike) -> bool:
        """True when a cell of ``path`` ((N, 2) cells) is impassable now."""
        p = np.asarray(path, dtype=np.int64).reshape(-1, 2)
        return bool((self._costs[p[:, 0], p[:, 1]] >= planners.INSCRIBED).any())
