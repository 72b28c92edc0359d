"""The robot's map knowledge: a local costmap the lidar updates, and replanning on it.

:class:`LocalCostmap` starts from the occupancy the robot knows (the static map, or less).
Each lidar scan marks the cells its rays hit as obstacles and clears the discovered
obstacles its rays pass through (the known static map is never cleared); marks not seen
again within a persistence time expire. Only the cells around the changes get new
costs (compiled, :mod:`._nav_kernels`, for the inscribed band the navigator uses; the
window re-inflated with the planner's inflation otherwise), so the costs always equal
those of the whole current occupancy inflated. The changes go to a
:class:`planners.Replanner`, which keeps MLB A*'s landmark tables while no move gets
cheaper. :class:`Navigator` adds replanning and the recovery behaviours. Pure numpy and
numba; no pygame, no env.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from enum import Enum
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

import planners
from planners.costmap import inflate

from . import _nav_kernels as NK
from .config import MapKnowledge
from .knowledge import inflation_of
from .reference import reference_from_result

__all__ = ["RECOVERIES", "Band", "LocalCostmap", "NavStats", "Navigator"]


#: Steady lidar marks (on cells not seen free shortly before) last this many times the
#: persistence of the marks of things that moved in.
STEADY_FACTOR = 12.0
_MOTION_WINDOW = 10.0  # [s] a cell seen free this recently and then hit: something moved in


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
    inflation : planners.ThesisInflation
        The planner's inflation (radius [cells], inscribed radius [m]).
    cost_model : planners.CostModel, optional
        Default ``CostModel.thesis()``.
    base : planners.Costmap, optional
        The map the replanner starts from, with its landmark tables: the inflation of an
        occupancy (its cells >= 254) that ``known`` contains. The known cells beyond it
        are added at once. Default: the inflation of ``known``.
    landmarks : planners.Landmarks, optional
        Tables for ``base`` (built on the first MLB A* query otherwise).
    tables : planners.Tables or {"exact", "rise_proof"}
        How the replanner keeps its tables (see :class:`planners.Replanner`).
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
        inflation: planners.ThesisInflation,
        *,
        cost_model: planners.CostModel | str | None = None,
        base: planners.Costmap | None = None,
        landmarks: planners.Landmarks | None = None,
        tables: planners.Tables | str = planners.Tables.EXACT,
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
            base = planners.Costmap.from_occupancy(self.known, resolution=self.resolution,
                                                   origin=self.origin, inflation=inflation)
        elif base.shape != self.known.shape:
            raise ValueError(f"base has shape {base.shape}, known {self.known.shape}")
        self.occupancy = np.asarray(base.costs >= planners.LETHAL).copy()
        self._base = base.costs
        self._added = (inflation if band is Band.FULL else
                       planners.ThesisInflation(0, inflation.inscribed_radius + margin))
        if (self.occupancy & ~self.known).any():
            raise ValueError("base has obstacles that known lacks")
        self._costs = np.array(base.costs)
        self.replanner = planners.Replanner(base, cost_model=cost_model, landmarks=landmarks,
                                            tables=tables)
        self.listeners: list[Any] = []
        self._pending: list[tuple[NDArray[np.int64], NDArray[np.uint8]]] = []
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
        self._fast = self._added is not self.inflation  # the inscribed band, compiled
        if self._fast:
            self._cover = np.zeros(n, np.int32)
            self._base_flat = np.ascontiguousarray(self._base).reshape(-1)
            self._costs_flat = self._costs.reshape(-1)
            self._off = NK.disc_offsets(self._added.inscribed_radius, self.resolution)
            self._out_cells = np.zeros((n, 2), np.int64)
            self._out_costs = np.zeros(n, np.uint8)
        extra = np.argwhere(self.known & ~self.occupancy)
        if len(extra):
            self._occ[extra[:, 0] * w + extra[:, 1]] = True
            self._apply(extra[:, 0] * w + extra[:, 1], np.zeros(0, np.int64))

    @property
    def costmap(self) -> planners.Costmap:
        """The costmap as it is now."""
        self.flush()
        return self.replanner.costmap

    @property
    def marks(self) -> int:
        """Lidar marks on the map now (obstacles it found beyond what is known)."""
        return int(np.count_nonzero(self._lidar))

    def observe(self, pose: ArrayLike, ranges: ArrayLike, angles: ArrayLike,
                max_range: float, t: float = 0.0) -> int:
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
        """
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

    def track(self, cells: ArrayLike) -> int:
        """Make ``cells`` ((N, 2) row, col) the obstacles known from outside the lidar (the
        moving agents' footprints, with full map knowledge): marked now, and cleared when
        a later call leaves them out. Returns the number of cells that changed."""
        new = np.asarray(cells, dtype=np.int64).reshape(-1, 2)
        w = self.occupancy.shape[1]
        self._stamp += 1
        self._n_tracked, nm, nc = NK.track(
            np.ascontiguousarray(new[:, 0] * w + new[:, 1]), self._occ, self._known,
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
                               self._base_flat, self._cover, self._costs_flat, *self._off,
                               h, w, self._stamps, self._stamp, self._out_cells,
                               self._out_costs)
            if n == 0:
                return
            self._tell(self._out_cells[:n].copy(), self._out_costs[:n].copy())
            return
        flat = np.concatenate([marked, cleared])
        self._reinflate(np.stack(np.divmod(flat, w), axis=1), h, w)

    def _tell(self, cells: NDArray[np.int64], values: NDArray[np.uint8]) -> None:
        """Pass cost changes on: at once to the listeners, to the replanner when it next
        plans (:meth:`flush`; one edit for many scans, the same costs in the end)."""
        self._pending.append((cells, values))
        if len(self._pending) >= _MAX_PENDING:
            self.flush()
        for listener in self.listeners:
            listener.update_cells(cells, values)

    def flush(self) -> None:
        """Hand the replanner the cost changes not yet given to it, in order."""
        if not self._pending:
            return
        pending, self._pending = self._pending, []
        if len(pending) == 1:
            self.replanner.update_cells(*pending[0])
            return
        self.replanner.update_cells(np.concatenate([c for c, _ in pending]),
                                    np.concatenate([v for _, v in pending]))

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
        parts = [p for p in parts if p is not None]
        if not parts:
            return
        self._tell(np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts]))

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
            added = occ & (self._base[pr0:pr1, pc0:pc1] < planners.LETHAL)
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
             planner: str = "mlb_astar") -> planners.PlanResult:
        """Plan on the map as the robot knows it now (start and goal in metres)."""
        self.flush()
        return self.replanner.plan(start_xy, goal_xy, planner, frame="world")

    def blocked(self, path: ArrayLike) -> bool:
        """True when a cell of ``path`` ((N, 2) cells) is impassable now."""
        p = np.asarray(path, dtype=np.int64).reshape(-1, 2)
        return bool((self._costs[p[:, 0], p[:, 1]] >= planners.INSCRIBED).any())


_START_SEARCH = 1.0  # [m] how far from the robot a passable start cell is looked for
_BLOCKED_INTERVAL = 0.3  # [s] at least between two replans for a blocked path
_ONE_BOX = 96  # [cells] changes spread wider are re-inflated tile by tile
_TILE = 64  # [cells]
_MAX_PENDING = 64  # cost edits kept for the replanner before they are handed over
_ON_PATH = 0.3  # [m] closer to its path, a robot on an unchanged map needs no new plan
_PROGRESS_RADIUS = 0.5  # [m] the robot makes progress when it gets this far from where it was
_FAILING = 2.0  # [s] of replans failing in a row that call for a recovery
_CLEAR_RADIUS = 2.0  # [m] the first recovery keeps the marks within this of the robot
_ROTATE = 2.1  # [s] the second turns on the spot this long (about half a turn at 1.5 rad/s)
_BACKUP = 1.5  # [s] the third backs up this long at _BACKUP_SPEED
_BACKUP_SPEED = 0.2  # [m/s]
_BACKUP_ROOM = 0.5  # [m] of lidar range behind needed beyond the robot's radius to back up
_WAIT = 3.0  # [s] the fourth stands still this long
#: The recovery behaviours, in the order they are tried (then again from the first).
RECOVERIES = ("clear", "rotate", "backup", "wait")


@dataclass
class NavStats:
    """What a :class:`Navigator` did in one episode.

    Attributes
    ----------
    replans : int
        Plans made after the first (periodic or because the path was blocked).
    blocked : int
        Replans triggered by an obstacle on the path ahead.
    failed : int
        Replans that found no path (the old one is kept, the robot waits).
    times : list of float
        Wall-clock time [s] of each replan that found a path: the search, table rebuilds
        included, and for D* Lite also the repair of its search after the map changes
        since the last plan.
    """

    replans: int = 0
    blocked: int = 0
    failed: int = 0
    times: list[float] = field(default_factory=list)
    #: Recovery behaviours started, by name (see :data:`RECOVERIES`).
    recoveries: dict[str, int] = field(default_factory=lambda: dict.fromkeys(RECOVERIES, 0))
    #: Lidar marks cleared by the "clear" recoveries.
    cleared_marks: int = 0


class Navigator:
    """The robot's navigation stack: what it knows of the map, and its plans.

    At :meth:`reset` it builds a :class:`LocalCostmap` on what the robot knows
    (``map_knowledge``: ``"full"`` the whole map with the moving agents, ``"static_only"``
    the static map with the pallets of the episode, ``"partial"`` the static map without
    object areas and pallets) and plans. At each :meth:`update` the lidar scan (or, with
    full knowledge, the agents' true footprints) updates the costmap; it replans when a
    cell of the path within ``replan_horizon`` metres ahead became impassable (at most
    every 0.3 s), and every ``replan_period`` seconds (0: only when blocked), if
    ``replanning`` is on. The robot's map is the floor map (the tables' map) with what it
    knows beyond it inflated to the inscribed radius only (``band="inscribed"``), so the
    floor's exact landmark tables serve every replan. Lidar marks not seen again for
    ``mark_persistence`` seconds are cleared.

    With ``replanning`` and ``recovery``, a robot that has not moved 0.5 m from where it
    was for ``recovery_timeout`` seconds, or whose replans have failed for 2 s, starts a
    recovery behaviour, the next of :data:`RECOVERIES` each time (as Nav2's behaviour
    tree does): ``"clear"`` the lidar marks farther than 2 m (and replan), ``"rotate"`` on
    the spot for 2.1 s, ``"backup"`` at 0.2 m/s for 1.5 s (when the lidar sees room
    behind), ``"wait"`` 3 s. While one runs, :attr:`command` holds the command the env
    applies instead of the controller's action; progress starts the order again.

    Parameters
    ----------
    config : EnvConfig
        Uses ``planner``, ``map_knowledge``, ``replanning``, ``replan_period``,
        ``replan_horizon``, ``obstacle_margin``, ``smoothing_threshold`` and the lidar
        settings.
    """

    def __init__(self, config: Any) -> None:
        self.config = config
        self.local: LocalCostmap | None = None
        self.stats = NavStats()
        #: The latest plans' polylines [m], oldest first (at most 8), for drawing.
        self.plans: list[NDArray[np.float64]] = []
        #: The incremental planner's search (D* Lite) kept over the episode, or None.
        self._incremental: Any = None
        self._cells: NDArray[np.int64] = np.zeros((0, 2), np.int64)
        self._arc_cells: NDArray[np.float64] = np.zeros(0)
        self._goal: NDArray[np.float64] = np.zeros(2)
        self._last = 0.0
        self._repairs: _Timed | None = None
        #: The running recovery behaviour's name, or "".
        self.recovery = ""
        #: (speed action, turn action, reverse speed [m/s]) while a recovery drives the
        #: robot, else None.
        self.command: tuple[float, float, float] | None = None
        self._until = 0.0
        self._level = 0
        self._anchor = np.zeros(2)
        self._anchor_t = 0.0
        self._failing_since: float | None = None
        self._turn = 1.0
        self._changes = 0  # cells changed since the last plan
        #: The recovery behaviours of the episode as they started: (t [s], name, x [m],
        #: y [m]), for drawing.
        self.events: list[tuple[float, str, float, float]] = []
        #: Time [s] of the last update.
        self.time = 0.0

    def reset(self, scene: Any, base: planners.Costmap, landmarks: planners.Landmarks | None,
              start: NDArray[np.float64], goal: NDArray[np.float64],
              known_cells: NDArray[np.int64] | None = None) -> Any:
        """Start an episode: the local costmap on ``base`` (the floor map, with
        ``landmarks`` for it), with ``known_cells`` ((N, 2) row, col: the pallets the robot
        knows of) added in the inscribed band and never cleared, and the first plan (a
        ReferencePath).

        Raises planners.NoPathError when the known map has no path."""
        cfg = self.config
        known = base.costs >= planners.LETHAL
        if known_cells is not None and len(known_cells):
            known = known.copy()
            known[known_cells[:, 0], known_cells[:, 1]] = True
        self.local = LocalCostmap(known, scene.resolution, scene.origin,
                                  inflation_of(scene, cfg), base=base, landmarks=landmarks,
                                  band=Band.INSCRIBED, margin=cfg.obstacle_margin)
        self.local.persistence = cfg.mark_persistence if cfg.mark_persistence > 0 else None
        self.stats = NavStats()
        self.plans = []
        self.recovery = ""
        self.command = None
        self._level = 0
        self._until = 0.0
        self._turn = 1.0
        self._anchor = np.asarray(start, dtype=np.float64)[:2].copy()
        self._anchor_t = 0.0
        self._failing_since = None
        self._changes = 0
        self.events = []
        self.time = 0.0
        self._goal = np.asarray(goal, dtype=np.float64)
        self._incremental = None
        self._repairs = None
        incremental = cfg.planner_spec.incremental
        if incremental is not None:
            lc = self.local
            cell = self._passable_near(self._cell(start))
            self._incremental = incremental(lc.costmap, cell, self._cell(goal),
                                            smoothing_threshold=cfg.smoothing_threshold)
            self._repairs = _Timed(self._incremental)
            lc.listeners.append(self._repairs)
        t0 = time.perf_counter()
        result = self._search(start)
        path = reference_from_result(result, start, goal, time.perf_counter() - t0)
        self._adopt(result, path)
        self._last = 0.0
        return path

    def update(self, t: float, pose: tuple[float, float, float], ranges: NDArray[np.float64],
               angles: NDArray[np.float64], arc: float, agents: Any = None,
               cross: float = 0.0) -> Any:
        """Fold in the sensing of time ``t`` [s]; return a new ReferencePath when it
        replanned, else None. ``arc``: the robot's arc length on the current path [m];
        ``agents``: the true agents (used only with full knowledge); ``cross``: the
        robot's distance from its path [m]. A periodic replan is skipped while the map
        has not changed since the last plan and the robot is within 0.3 m of its path
        (the plan would be the rest of the current one)."""
        cfg = self.config
        lc = self.local
        if lc is None:
            raise RuntimeError("Navigator.update before reset")
        if cfg.map_knowledge is MapKnowledge.FULL:
            cells = (agents.footprint_cells(lc.resolution, lc.origin, lc.occupancy.shape,
                                            0.5 * lc.resolution)
                     if agents is not None else np.zeros((0, 2), np.int64))
            changed = lc.track(cells)
        else:
            changed = lc._scan(pose[0], pose[1], pose[2], ranges, angles, cfg.lidar_range, t)
        if not cfg.replanning:
            return None
        self._changes += changed
        self.time = t
        force = cfg.recovery and self._recover(t, pose, ranges, angles)
        since = t - self._last
        blocked = changed > 0 and since >= _BLOCKED_INTERVAL - 1e-9 and self._blocked_ahead(arc)
        due = (cfg.replan_period > 0 and since >= cfg.replan_period - 1e-9
               and (self._changes > 0 or abs(cross) > _ON_PATH or self._failing_since is not None))
        if not (blocked or due or force):
            return None
        self._last = t
        start = np.array(pose[:2], dtype=np.float64)
        t0 = time.perf_counter()
        try:
            result = self._search(start)
        except (planners.NoPathError, planners.InvalidCellError):
            self.stats.failed += 1  # not timed: most fail at once (the goal is covered)
            self._repair_seconds()
            if self._failing_since is None:
                self._failing_since = t
            return None
        self._failing_since = None
        self._changes = 0
        seconds = time.perf_counter() - t0 + self._repair_seconds()
        self.stats.replans += 1
        self.stats.blocked += int(blocked)
        self.stats.times.append(seconds)
        path = reference_from_result(result, start, self._goal, seconds)
        self._adopt(result, path)
        return path

    def _recover(self, t: float, pose: tuple[float, float, float], ranges: NDArray[np.float64],
                 angles: NDArray[np.float64]) -> bool:
        """Run the recovery behaviours; True when a replan is due now (one just ended, or
        the marks were cleared)."""
        xy = np.array(pose[:2])
        if float(np.hypot(*(xy - self._anchor))) > _PROGRESS_RADIUS:
            self._anchor, self._anchor_t = xy, t
            if not self.recovery:
                self._level = 0
        if self.recovery:
            if t < self._until - 1e-9:
                return False
            self.recovery, self.command = "", None  # done: replan from here
            self._anchor, self._anchor_t = xy, t
            return True
        stuck = t - self._anchor_t >= self.config.recovery_timeout - 1e-9
        failing = (self._failing_since is not None
                   and t - self._failing_since >= _FAILING - 1e-9)
        if not (stuck or failing):
            return False
        self._anchor, self._anchor_t = xy, t
        if failing:
            self._failing_since = t
        name = RECOVERIES[self._level]
        self._level = (self._level + 1) % len(RECOVERIES)
        if name == "backup":
            behind = np.abs(np.remainder(angles + math.pi, 2 * math.pi) - math.pi) > 2.6
            room = float(ranges[behind].min()) if behind.any() else 0.0
            if room < self.config.robot_radius + _BACKUP_ROOM:
                name = RECOVERIES[self._level]  # no room: wait instead
                self._level = (self._level + 1) % len(RECOVERIES)
        self.stats.recoveries[name] += 1
        self.events.append((t, name, float(xy[0]), float(xy[1])))
        if name == "clear":
            self.stats.cleared_marks += self.local.clear_beyond(xy, _CLEAR_RADIUS)
            return True
        self.recovery = name
        if name == "rotate":
            self._turn = -self._turn
            self._until, self.command = t + _ROTATE, (-1.0, self._turn, 0.0)
        elif name == "backup":
            self._until, self.command = t + _BACKUP, (-1.0, 0.0, _BACKUP_SPEED)
        else:
            self._until, self.command = t + _WAIT, (-1.0, 0.0, 0.0)
        return False

    def _search(self, start: NDArray[np.float64]) -> planners.PlanResult:
        """A plan from ``start`` [m] (or the nearest passable cell to it) to the goal."""
        lc = self.local
        cfg = self.config
        cell = self._passable_near(self._cell(start))
        if self._incremental is not None:
            self._incremental.move_start(cell)
            return self._incremental.plan()
        lc.flush()
        return lc.replanner.plan(cell, self._cell(self._goal), cfg.planner,
                                 smoothing_threshold=cfg.smoothing_threshold)

    def _cell(self, xy: NDArray[np.float64]) -> tuple[int, int]:
        lc = self.local
        r, c = planners.world_to_cell(xy, lc.resolution, lc.origin).tolist()
        return int(r), int(c)

    def _repair_seconds(self) -> float:
        """D* Lite's time spent taking in map changes since the last call."""
        if self._repairs is None:
            return 0.0
        s, self._repairs.seconds = self._repairs.seconds, 0.0
        return s

    def _passable_near(self, cell: tuple[int, int]) -> tuple[int, int]:
        costs = self.local._costs
        h, w = costs.shape
        r, c = cell
        if 0 <= r < h and 0 <= c < w and costs[r, c] < planners.INSCRIBED:
            return cell
        k = max(1, round(_START_SEARCH / self.local.resolution))
        r0, r1, c0, c1 = max(r - k, 0), min(r + k + 1, h), max(c - k, 0), min(c + k + 1, w)
        ok = np.argwhere(costs[r0:r1, c0:c1] < planners.INSCRIBED)
        if len(ok) == 0:
            return cell  # the planner says what is wrong
        d = (ok[:, 0] + r0 - r) ** 2 + (ok[:, 1] + c0 - c) ** 2
        best = ok[int(np.argmin(d))]
        return int(best[0] + r0), int(best[1] + c0)

    def _adopt(self, result: planners.PlanResult, path: Any) -> None:
        self._cells = np.asarray(result.path, dtype=np.int64)
        xy = planners.cell_to_world(self._cells, self.local.resolution, self.local.origin)
        along = np.hypot(*np.diff(xy, axis=0).T) if len(xy) > 1 else np.zeros(0)
        self._arc_cells = np.concatenate([[0.0], np.cumsum(along)])
        self.plans = [*self.plans[-7:], path.points]

    def _blocked_ahead(self, arc: float) -> bool:
        """An impassable cell on the plan within ``replan_horizon`` of arc length ahead."""
        a = self._arc_cells
        if len(a) == 0:
            return False
        i0 = int(np.searchsorted(a, arc - 0.5))
        i1 = int(np.searchsorted(a, arc + self.config.replan_horizon))
        seg = self._cells[max(i0, 1) : i1 + 1]  # the start cell itself may be in a band
        return bool(len(seg)) and self.local.blocked(seg)


class _Timed:
    """Passes edits on to ``target`` and adds up the time they take."""

    def __init__(self, target: Any) -> None:
        self.target = target
        self.seconds = 0.0

    def update_cells(self, cells: NDArray[np.int64], values: NDArray[np.uint8]) -> None:
        t0 = time.perf_counter()
        self.target.update_cells(cells, values)
        self.seconds += time.perf_counter() - t0
