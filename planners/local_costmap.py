"""A costmap that sensing edits: the lidar marks and clears cells, and a replanner follows.

:class:`LocalCostmap` starts from the occupancy the robot knows (the static map, or less).
Each lidar scan marks the cells its rays hit as obstacles and clears the discovered
obstacles its rays pass through (the known static map is never cleared); marks not seen
again within a persistence time expire. Only the cells around the changes get new
costs (compiled, for the inscribed band; the window re-inflated with the planner's
inflation otherwise), so the costs always equal those of the whole current occupancy
inflated. The changes go to a :class:`~planners.Replanner`, which keeps MLB A*'s landmark
tables while no move gets cheaper.
"""

from __future__ import annotations

import math
from enum import Enum
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._kernels import local_costmap as NK
from .cost_model import CostModel
from .costmap import INSCRIBED, LETHAL, Costmap, ThesisInflation, inflate
from .landmarks import Landmarks
from .replanning import Replanner, Tables
from .result import PlanResult

__all__ = ["STEADY_FACTOR", "Band", "LocalCostmap"]


#: Steady lidar marks (on cells not seen free shortly before) last this many times the
#: persistence of the marks of things that moved in.
STEADY_FACTOR = 12.0
_MOTION_WINDOW = 10.0  # [s] a cell seen free this recently and then hit: something moved in


_ONE_BOX = 96  # [cells] changes spread wider are re-inflated tile by tile
_TILE = 64  # [cells]


class Band(str, Enum):
    """How a :class:`LocalCostmap` inflates the obstacles it adds beyond its base map (a
    ``str`` enum: the plain strings work too)."""

    FULL = "full"
    INSCRIBED = "inscribed"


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
    inflation : ThesisInflation
        The planner's inflation (radius [cells], inscribed radius [m]).
    cost_model : CostModel, optional
        Default ``CostModel.thesis()``.
    base : Costmap, optional
        The map the replanner starts from, with its landmark tables: the inflation of an
        occupancy (its cells >= 254) that ``known`` contains. The known cells beyond it
        are added at once. Default: the inflation of ``known``.
    landmarks : Landmarks, optional
        Tables for ``base`` (built on the first MLB A* query otherwise).
    tables : Tables or {"exact", "rise_proof"}
        How the replanner keeps its tables (see :class:`~planners.Replanner`).
    band : Band or {"full", "inscribed"}
        How the obstacles beyond ``base`` are inflated. ``"full"``: with ``inflation``, as
        ``base``'s (costs equal those of the whole occupancy inflated). ``"inscribed"``:
        only out to the inscribed radius, so that an added obstacle only makes cells
        impassable; every other cell keeps ``base``'s cost. Then costs only rise, to
        impassable, no move ever gets cheaper than on ``base``, and exact landmark tables
        of ``base`` stay exact lower bounds for good (never stale).
    margin : float
        [m] With ``band="inscribed"``, added obstacles make cells impassable out to the
        inscribed radius plus ``margin`` (room for obstacles that move).

    Attributes
    ----------
    listeners : list
        More :class:`planners.DStarLite` (or any object with ``update_cells``) told of
        every cost change, as the replanner is.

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
        inflation: ThesisInflation,
        *,
        cost_model: CostModel | str | None = None,
        base: Costmap | None = None,
        landmarks: Landmarks | None = None,
        tables: Tables | str = Tables.EXACT,
        band: Band | str = Band.FULL,
        margin: float = 0.0,
    ) -> None:
        try:
            band = Band(band)
        except ValueError:
            raise ValueError(f"band must be 'full' or 'inscribed', got {band!r}") from None
        self.known = np.array(known, dtype=bool)
        self.known.flags.writeable = False
        self.resolution = float(resolution)
        self.origin = (float(origin[0]), float(origin[1]))
        self.inflation = inflation
        if base is None:
            base = Costmap.from_occupancy(self.known, resolution=self.resolution,
                                                   origin=self.origin, inflation=inflation)
        elif base.shape != self.known.shape:
            raise ValueError(f"base has shape {base.shape}, known {self.known.shape}")
        self.occupancy = np.asarray(base.costs >= LETHAL).copy()
        self._base = base.costs
        self._added = (inflation if band is Band.FULL else
                       ThesisInflation(0, inflation.inscribed_radius + margin))
        if (self.occupancy & ~self.known).any():
            raise ValueError("base has obstacles that known lacks")
        self._costs = np.array(base.costs)
        self._costs_all = self._costs.reshape(-1)
        self.replanner = Replanner(base, cost_model=cost_model, landmarks=landmarks,
                                            tables=tables)
        # With the inscribed band every edit of the replanner's map makes cells impassable
        # or gives them back their cost in ``base``: tables built on ``base`` cannot go
        # stale, and the replanner need not track cheaper moves.
        self.replanner._rises_only = band is Band.INSCRIBED and landmarks is not None
        self.listeners: list[Any] = []
        reach_cells = max(float(self._added.radius),
                          self._added.inscribed_radius / self.resolution)
        self._reach = math.ceil(reach_cells) + 1
        #: [s] how long a lidar mark lasts without being seen again (None: for good);
        #: a mark on a cell the lidar saw free shortly before (something that moved in).
        self.persistence: float | None = None
        #: [s] the same for the other marks (obstacles that were there before the robot
        #: looked: pallets, and agents first seen standing), by default
        #: ``STEADY_FACTOR`` times :attr:`persistence`.
        self.steady_persistence: float | None = None
        h, w = self.known.shape
        n = h * w
        # Flat views and buffers of the compiled kernels (see _nav_kernels).
        self._occ = self.occupancy.reshape(-1)
        self._known = self.known.reshape(-1)
        self._lidar = np.zeros(n, np.uint8)  # 1: a mark of the lidar (it can expire)
        self._seen = np.zeros(n)  # [s] when each mark was last hit
        self._free_seen = np.full(n, -np.inf)  # [s] when each cell was last seen free
        self._tracked = np.zeros(n, np.uint8)
        self._stamps = np.zeros(n, np.int64)
        self._stamp = 0
        self._marks_list = np.zeros(n, np.int64)
        self._n_marks = 0
        self._tracked_list = np.zeros(n, np.int64)
        self._n_tracked = 0
        self._marked = np.zeros(n, np.int64)
        self._cleared = np.zeros(n, np.int64)
        # The cells whose cost changed since the replanner's last edit, each once.
        self._dirty = np.zeros(n, np.uint8)
        self._dirty_list = np.zeros(n, np.int64)
        self._n_dirty = 0
        self._fast = self._added is not self.inflation  # the inscribed band, compiled
        if self._fast:
            self._cover = np.zeros(n, np.int32)
            self._base_flat = np.ascontiguousarray(self._base).reshape(-1)
            self._costs_flat = self._costs.reshape(-1)
            self._disc = NK.disc_rows(self._added.inscribed_radius, self.resolution)
            self._touched = np.zeros(n, np.int64)
            self._out_cells = np.zeros((n, 2), np.int64)
            self._out_costs = np.zeros(n, np.uint8)
        extra = np.argwhere(self.known & ~self.occupancy)
        if len(extra):
            self._occ[extra[:, 0] * w + extra[:, 1]] = True
            self._apply(extra[:, 0] * w + extra[:, 1], np.zeros(0, np.int64))

    @property
    def costmap(self) -> Costmap:
        """The costmap as it is now."""
        self.flush()
        return self.replanner.costmap

    @property
    def costs(self) -> NDArray[np.uint8]:
        """The uint8 costs as they are now (a read-only view of the live array)."""
        view = self._costs.view()
        view.flags.writeable = False
        return view

    @property
    def marks(self) -> int:
        """Lidar marks on the map now (obstacles it found beyond what is known)."""
        return int(np.count_nonzero(self._lidar))

    def observe(self, pose: ArrayLike, ranges: ArrayLike, angles: ArrayLike,
                max_range: float, t: float = 0.0, *, checked: bool = False) -> int:
        """Fold one lidar scan in; return the number of cells whose occupancy changed.

        Each hit marks its cell (and notes it seen at ``t``); the rays clear the marks
        they pass through. With :attr:`persistence` set, marks not hit again for longer
        than that are cleared too (the known map never is).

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
        t : float
            Time of the scan [s] (for the marks' expiry).
        checked : bool
            The caller guarantees contiguous float64 ``ranges`` and ``angles`` of one
            length, all finite, and ``max_range > 0``: skip the checks (the hot path of a
            navigation stack that owns those arrays).
        """
        if checked:
            x0, y0, th0 = pose  # type: ignore[misc, str-unpack]
            return self._scan(float(x0), float(y0), float(th0), ranges,  # type: ignore[arg-type]
                              angles, float(max_range), float(t))  # type: ignore[arg-type]
        x, y, th = (float(v) for v in np.asarray(pose, dtype=np.float64).reshape(3))
        r = np.ascontiguousarray(ranges, dtype=np.float64).ravel()
        a = np.ascontiguousarray(angles, dtype=np.float64).ravel()
        if r.shape != a.shape:
            raise ValueError(f"ranges {r.shape} and angles {a.shape} differ in length")
        if not (np.all(np.isfinite(r)) and math.isfinite(max_range) and max_range > 0):
            raise ValueError("ranges and max_range must be finite, max_range > 0")
        return self._scan(x, y, th, r, a, float(max_range), float(t))

    def _scan(self, x: float, y: float, th: float, r: NDArray[np.float64],
              a: NDArray[np.float64], max_range: float, t: float) -> int:
        """:meth:`observe` on checked input (contiguous float64 arrays, finite)."""
        h, w = self.known.shape
        if self._fast:  # the whole of it in one compiled call
            if self.persistence is None:
                keep, steady = -1.0, -1.0
            else:
                keep = float(self.persistence)
                steady = (STEADY_FACTOR * keep if self.steady_persistence is None
                          else float(self.steady_persistence))
            nm, nc, n, self._n_marks, self._n_dirty = NK.sense(
                x, y, th, r, a, max_range, t, self.resolution, self.origin[0],
                self.origin[1], h, w, self._occ, self._known, self._lidar, self._seen,
                self._free_seen, _MOTION_WINDOW, self._stamps, self._stamp + 1, self._marked,
                self._cleared, self._marks_list, self._n_marks, keep, steady,
                self._base_flat, self._cover, self._costs_flat, *self._disc, self._touched,
                self._out_cells, self._out_costs, self._dirty, self._dirty_list, self._n_dirty)
            self._stamp += 2
            if n and self.listeners:
                self._tell(self._out_cells[:n].copy(), self._out_costs[:n].copy())
            return nm + nc
        self._stamp += 1
        nm, nc = NK.scan(x, y, th, r, a, max_range, self.resolution, self.origin[0],
                         self.origin[1], h, w, self._occ, self._known, self._lidar,
                         self._seen, self._free_seen, _MOTION_WINDOW, t,
                         self._stamps, self._stamp, self._marked, self._cleared)
        lst = self._marks_list
        lst[self._n_marks : self._n_marks + nm] = self._marked[:nm]
        self._n_marks += nm
        if self.persistence is not None:
            steady = (STEADY_FACTOR * self.persistence if self.steady_persistence is None
                      else self.steady_persistence)
            self._n_marks, nc = NK.expire(self._occ, self._lidar, self._seen, lst,
                                          self._n_marks, t, float(self.persistence),
                                          float(steady), 0.0, 0.0, -1.0, self.resolution,
                                          self.origin[0],
                                          self.origin[1], w, self._cleared, nc)
        if nm == 0 and nc == 0:
            return 0
        self._apply(self._marked[:nm], self._cleared[:nc])
        return nm + nc

    def clear_beyond(self, xy: ArrayLike, radius: float) -> int:
        """Clear every lidar mark farther than ``radius`` [m] from ``xy`` [m] (Nav2's
        ClearCostmapExceptRegion); return how many were cleared."""
        x, y = (float(v) for v in np.asarray(xy, dtype=np.float64).reshape(2))
        w = self.known.shape[1]
        self._n_marks, nc = NK.expire(self._occ, self._lidar, self._seen, self._marks_list,
                                      self._n_marks, 0.0, -1.0, -1.0, x, y, float(radius),
                                      self.resolution, self.origin[0], self.origin[1], w,
                                      self._cleared, 0)
        if nc:
            self._apply(np.zeros(0, np.int64), self._cleared[:nc])
        return int(nc)

    def track(self, cells: ArrayLike, count: int | None = None) -> int:
        """Make ``cells`` ((N, 2) row, col) the obstacles known from outside the lidar (the
        moving agents' footprints, with full map knowledge): marked now, and cleared when
        a later call leaves them out. Returns the number of cells that changed.
        ``count``: only the first ``count`` rows of ``cells`` (a buffer filled anew each
        time; then ``cells`` must be a C-contiguous (N, 2) int64 array)."""
        new = cells if (type(cells) is np.ndarray and cells.dtype == np.int64
                        and cells.ndim == 2 and cells.shape[1] == 2) else (
            np.asarray(cells, dtype=np.int64).reshape(-1, 2))
        h, w = self.occupancy.shape
        n_new = len(new) if count is None else int(count)
        if not 0 <= n_new <= len(new):
            raise ValueError(f"count must be in [0, {len(new)}], got {count!r}")
        if n_new == 0 and self._n_tracked == 0:
            return 0  # nothing tracked, nothing to track
        if self._fast:  # the whole of it in one compiled call
            self._stamp += 1
            self._n_tracked, nm, nc, n, self._n_dirty = NK.track_band(
                new, n_new, h, w, self._occ, self._known, self._tracked, self._tracked_list,
                self._n_tracked, self._stamps, self._stamp, self._marked, self._cleared,
                self._base_flat, self._cover, self._costs_flat, *self._disc, self._touched,
                self._out_cells, self._out_costs, self._dirty, self._dirty_list,
                self._n_dirty, bool(self.listeners))  # listeners (D* Lite) get the order
            self._stamp += 1
            if n and self.listeners:
                self._tell(self._out_cells[:n].copy(), self._out_costs[:n].copy())
            return nm + nc
        new = new[:n_new]
        self._stamp += 1
        self._n_tracked, nm, nc = NK.track(
            new, w, self._occ, self._known,
            self._tracked, self._tracked_list, self._n_tracked, self._stamps, self._stamp,
            self._marked, self._cleared)
        if nm == 0 and nc == 0:
            return 0
        self._apply(self._marked[:nm], self._cleared[:nc])
        return nm + nc

    def _apply(self, marked: NDArray[np.int64], cleared: NDArray[np.int64]) -> None:
        """The occupancy of the flat cells ``marked`` and ``cleared`` changed: update the
        costs around them and tell the replanner and the listeners."""
        h, w = self.occupancy.shape
        if self._fast:
            self._stamp += 1
            n = NK.band_update(marked, len(marked), cleared, len(cleared), self._occ,
                               self._base_flat, self._cover, self._costs_flat, *self._disc,
                               h, w, self._stamps, self._stamp, self._touched, self._out_cells,
                               self._out_costs)
            if n == 0:
                return
            self._n_dirty = NK.note_dirty(self._out_cells, n, w, self._dirty, self._dirty_list,
                                          self._n_dirty)
            if self.listeners:
                self._tell(self._out_cells[:n].copy(), self._out_costs[:n].copy())
            return
        flat = np.concatenate([marked, cleared])
        self._reinflate(np.stack(np.divmod(flat, w), axis=1), h, w)

    def _tell(self, cells: NDArray[np.int64], values: NDArray[np.uint8]) -> None:
        """Pass cost changes on to the listeners at once."""
        for listener in self.listeners:
            listener.update_cells(cells, values)

    def pending(self) -> tuple[NDArray[np.int64], NDArray[np.uint8]]:
        """The flat cells (``row * W + col``) whose cost changed since the replanner's last
        edit (:meth:`flush`), each once, and the flat costs as the replanner has them
        (the map of its last plan); both read-only views."""
        cells = self._dirty_list[: self._n_dirty]
        before = self.replanner._costs.reshape(-1)
        cells.flags.writeable = False
        before.flags.writeable = False
        return cells, before

    def flush(self) -> None:
        """Hand the replanner the cells whose cost changed since its last edit, each once
        with its cost now: the replanner's graph and its tables' bookkeeping depend only
        on the costs they end with, so one edit of the net changes leaves them as the
        edits in turn would (a cell marked and cleared again in between is no edit)."""
        if self._n_dirty == 0:
            return
        cells = self._dirty_list[: self._n_dirty].copy()
        self._n_dirty = 0
        self._dirty[cells] = 0
        values = self._costs_all[cells]
        now = self.replanner._costs.reshape(-1)[cells]
        moved = values != now
        if moved.any():
            self.replanner._edit(cells[moved], values[moved])

    def _reinflate(self, changed: NDArray[np.int64], h: int, w: int) -> None:
        """Recompute the costs around ``changed``: one box around them all when they lie
        close together (a lidar scan), else one box per tile of cells that changed (the
        agents of the whole map, with full knowledge)."""
        lo, hi = changed.min(axis=0), changed.max(axis=0)
        if (hi - lo).max() <= _ONE_BOX:
            parts = [self._reinflate_box(changed, h, w)]
        else:
            tile = changed // _TILE
            key = tile[:, 0] * (w // _TILE + 1) + tile[:, 1]
            order = np.argsort(key, kind="stable")
            key = key[order]
            starts = np.flatnonzero(np.r_[True, key[1:] != key[:-1]])
            parts = [self._reinflate_box(p, h, w) for p in np.split(changed[order], starts[1:])]
        found = [p for p in parts if p is not None]
        if not found:
            return
        for cells, _ in found:
            self._n_dirty = NK.note_dirty(cells, len(cells), w, self._dirty, self._dirty_list,
                                          self._n_dirty)
        self._tell(np.concatenate([p[0] for p in found]), np.concatenate([p[1] for p in found]))

    def _reinflate_box(self, changed: NDArray[np.int64], h: int,
                       w: int) -> tuple[NDArray[np.int64], NDArray[np.uint8]] | None:
        """Recompute the costs of the box around ``changed`` from the occupancy around it;
        return the cells whose cost changed and their new costs (None for none)."""
        k = self._reach
        r0, c0 = changed.min(axis=0) - k
        r1, c1 = changed.max(axis=0) + k + 1
        r0, c0, r1, c1 = max(r0, 0), max(c0, 0), min(r1, h), min(c1, w)
        # The obstacles that decide a box cell's cost lie within k of it.
        pr0, pc0, pr1, pc1 = max(r0 - k, 0), max(c0 - k, 0), min(r1 + k, h), min(c1 + k, w)
        occ = self.occupancy[pr0:pr1, pc0:pc1]
        if self._added is self.inflation:
            new = inflate(occ, self._added, self.resolution)
        else:  # only what is not in the base, inscribed, over the base's costs
            added = occ & (self._base[pr0:pr1, pc0:pc1] < LETHAL)
            new = np.maximum(inflate(added, self._added, self.resolution),
                             self._base[pr0:pr1, pc0:pc1])
        new = new[r0 - pr0 : r1 - pr0, c0 - pc0 : c1 - pc0]
        old = self._costs[r0:r1, c0:c1]
        dr, dc = np.nonzero(new != old)
        if len(dr) == 0:
            return None
        old[dr, dc] = new[dr, dc]
        return np.stack([dr + r0, dc + c0], axis=1), new[dr, dc]

    def plan(self, start_xy: ArrayLike, goal_xy: ArrayLike,
             planner: str = "mlb_astar") -> PlanResult:
        """Plan on the map as the robot knows it now (start and goal in metres)."""
        self.flush()
        return self.replanner.plan(np.asarray(start_xy, dtype=np.float64),
                                   np.asarray(goal_xy, dtype=np.float64), planner, frame="world")

    def blocked(self, path: ArrayLike) -> bool:
        """True when a cell of ``path`` ((N, 2) cells) is impassable now."""
        p = np.asarray(path, dtype=np.int64).reshape(-1, 2)
        return bool((self._costs[p[:, 0], p[:, 1]] >= INSCRIBED).any())


