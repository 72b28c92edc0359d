"""The ``"mapf"`` coordinator: lifelong PIBT on the coarse grid, executed through an
action dependency graph (Hönig et al., 2019) by asynchronous robots.

The plan is a growing sequence of coarse configurations (one per coarse step). Every
move of a robot into a cell is a *visit*; each cell keeps its visits in planned order (a
queue) and each robot its own visits in order (a chain). A robot's next visit is
*released* when it is the head of its cell's queue (every visit planned through that
cell before it is done); a visit is *done* when the robot has reached the next one. The
robot drives along the centres of its released visits. See ``docs/fleet_coordination.md``
for the safety and liveness argument.
"""

from __future__ import annotations

import hashlib
import time
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from planners.mapf._kernels.pibt import initial_priorities

from ._kernels import capsule_cells, count_pending, escape_row, plan_steps, rect_cells
from .adg import DependencyGraph
from .coarse_grid import CoarseGrid, build_coarse_grid
from .errors import CoordinationError
from .interface import Directives, FleetMap
from .oracle import ORACLES, DistanceOracle

__all__ = ["MAPFCoordinator", "MAPFOptions"]


@dataclass(frozen=True)
class MAPFOptions:
    """Options of the ``"mapf"`` coordinator.

    Attributes
    ----------
    cell_size : float
        Coarse cell side [m]; the tracking tolerance is ``(cell_size - 2 robot_radius -
        margin) / 2`` (0.1 m for 0.8 m cells and a 0.3 m robot).
    margin : float
        Extra gap [m] kept between discs and between a disc and an obstacle.
    offset : tuple of float, optional
        Shift [m] of the coarse grid; None tries ``align_steps ** 2`` and keeps the best.
    align_steps : int
    horizon : int
        Coarse steps the plan may run ahead of the slowest robot that is not pinned;
        also the most planned moves a robot may have (one that has them stays put in
        the steps planned next, an obstacle the others plan around).
    stall : float
        [s] a robot with planned visits that completes none for this long (stopped for a
        person, or waiting behind such a robot) is *pinned*: the plan no longer waits
        for it until it has driven all the visits it has.
    batch : int
        Coarse steps planned per extension.
    min_pending : int
        The plan is extended when a robot has fewer planned moves left than this and its
        plan does not end on its goal (more: longer released polylines, less braking).
    oracle : {"bfs", "landmarks"}
        Distance rows for PIBT (see :mod:`.oracle`).
    swap : bool
        PIBT with LaCAM3's swap operation (for head-on meetings in one-cell aisles).
    rotation_retries : int
        Times a PIBT step holding a rotation is redone with a cell of the rotation
        closed, before the rotation is made to wait.
    replan : bool
        Make the plan anew from the released ends whenever it is extended: the visits
        not released yet are forgotten, so a robot that is slow or stopped only holds
        the cells released to it and the others are planned around it (no lag limit,
        nobody is pinned). False: extend the plan from its end, never more than
        ``horizon`` steps ahead of the slowest robot that is not pinned (``stall``).
    release : int
        Most visits released to a robot beyond the one it has reached (cells it may
        drive through without waiting; 4: 3.2 m with 0.8 m cells, more than the 0.72 m
        a robot needs to stop from 1.2 m/s). N = 20, seed 1002: unlimited, a robot at a
        drop slot waited 21 s for a robot 10 m away whose 16-cell released path crossed
        the cell in front of it.
    straight : bool
        Break PIBT's ties between equally short moves towards L-shaped paths (few
        turns, each of which costs a differential-drive robot a turn on the spot)
        instead of at random. Off by default: with it, delayed robots in the property
        test waited over 30 s on some seeds (see docs/fleet_coordination.md).
    """

    cell_size: float = 0.8
    margin: float = 0.0
    offset: tuple[float, float] | None = None
    align_steps: int = 4
    horizon: int = 16
    stall: float = 20.0
    batch: int = 8
    min_pending: int = 4
    oracle: str = "bfs"
    swap: bool = True
    rotation_retries: int = 4
    replan: bool = True
    release: int = 4
    straight: bool = False

    def __post_init__(self) -> None:
        for name in ("horizon", "batch", "min_pending", "align_steps", "rotation_retries",
                     "release"):
            v = getattr(self, name)
            low = 0 if name == "rotation_retries" else 1
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < low:
                raise CoordinationError(f"{name} must be an int >= {low}, got {v!r}")
        if self.batch > self.horizon:
            raise CoordinationError(f"batch ({self.batch}) must not exceed horizon "
                                    f"({self.horizon})")
        if isinstance(self.stall, bool) or not isinstance(self.stall, (int, float)) or \
                not self.stall > 0:
            raise CoordinationError(f"stall must be a number > 0 [s], got {self.stall!r}")
        if self.oracle not in ORACLES:
            raise CoordinationError(f"unknown oracle {self.oracle!r}; choose one of "
                                    f"{', '.join(ORACLES)}")


_GRID_CACHE: dict[tuple, CoarseGrid] = {}
#: Coarse steps nearer to a goal than its owner's plan end that make another asker the
#: owner (N = 10, seed 1005: a robot waited 33 s beside a pick spot while the owner drove
#: there from 12 m away). Ownership never flips back: the new owner is nearer.
_HANDOVER = 2
#: [s] after an extension that moved no robot that needed moves, the next one is tried
#: this much later at the latest (PIBT's priorities have grown meanwhile)
_RETRY_S = 1.0
#: [s] without a completed visit after which a waiting robot goes to the top of PIBT's
#: priorities at the next replan (N = 40, seed 1009: a robot at a drop slot waited 30 s
#: to enter the busy aisle in front of it; every replan gave the cell to a robot on a
#: longer trip, of higher priority)
_LATE_S = 10.0
#: [s] between replans for a changed keep-out (the agents move every tick)
_KEEP_OUT_S = 0.3
#: Distance scale of PIBT's rows with ``straight`` (the tie-break term stays below it).
_STRAIGHT = 64


def _grid_for(fm: FleetMap, o: MAPFOptions) -> CoarseGrid:
    key = (hashlib.sha1(np.packbits(fm.blocked).tobytes()).hexdigest(), fm.blocked.shape,
           float(fm.resolution), tuple(map(float, fm.origin)), float(fm.robot_radius),
           o.cell_size, o.margin, o.offset, o.align_steps)
    g = _GRID_CACHE.get(key)
    if g is None:
        if len(_GRID_CACHE) > 16:
            _GRID_CACHE.clear()
        g = build_coarse_grid(fm, o.cell_size, margin=o.margin, offset=o.offset,
                              align_steps=o.align_steps)
        _GRID_CACHE[key] = g
    return g


class MAPFCoordinator:
    """Lifelong MAPF coordination of a fleet on a coarse grid (``make_coordinator("mapf",
    **options)``; options: :class:`MAPFOptions`).

    Examples
    --------
    >>> import numpy as np
    >>> blocked = np.zeros((64, 64), bool); blocked[[0, -1], :] = blocked[:, [0, -1]] = True
    >>> fm = FleetMap(blocked, 0.05, (0.0, 0.0), 0.3)
    >>> c = MAPFCoordinator(offset=(0.0, 0.0))
    >>> grid = c.prepare(fm)              # the coarse grid: 2 x 2 free cells of 0.8 m here
    >>> starts = np.array([c.snap((1.0, 1.0)), c.snap((2.2, 2.2))])
    >>> c.reset(fm, starts, np.random.default_rng(0))
    >>> c.set_goal(0, np.array([2.0, 1.2]))
    >>> d = c.update(starts, 0.0)
    >>> d.waypoints[0].round(2).tolist(), bool(d.hold[1])
    ([[1.2, 1.2], [2.0, 1.2]], True)
    """

    name = "mapf"

    def __init__(self, **options: object) -> None:
        try:
            self.options = MAPFOptions(**options)  # type: ignore[arg-type]
        except TypeError as e:
            raise CoordinationError(f"bad option for the 'mapf' coordinator: {e}") from None
        self.grid: CoarseGrid | None = None
        self._n = 0

    # ------------------------------------------------------------------ small helpers
    def _need_grid(self) -> CoarseGrid:
        if self.grid is None:
            raise CoordinationError("call reset(fleet_map, positions, rng) first")
        return self.grid

    def cell_of(self, position: ArrayLike) -> tuple[int, int] | None:
        """The coarse cell ``(row, col)`` holding world ``position`` [m], None off the
        coarse graph."""
        return self._need_grid().cell_of(position)

    def snap(self, position: ArrayLike) -> NDArray[np.float64]:
        """The nearest free coarse-cell centre [m] (for spawns, task spots, parking)."""
        return self._need_grid().snap(position)

    @property
    def tolerance(self) -> float:
        """The tracking tolerance [m] each robot's centre must keep to its polyline."""
        return self._need_grid().tolerance

    def prepare(self, fleet_map: FleetMap) -> CoarseGrid:
        """Build (or fetch from the cache) the coarse grid of ``fleet_map`` before a
        reset, so that ``snap`` and ``cell_of`` work for placing spawns."""
        if not isinstance(fleet_map, FleetMap):
            raise CoordinationError(f"fleet_map must be a FleetMap, got "
                                    f"{type(fleet_map).__name__}")
        self.grid = _grid_for(fleet_map, self.options)
        return self.grid

    # ------------------------------------------------------------------------- reset
    def reset(self, fleet_map: FleetMap, positions: ArrayLike,
              rng: np.random.Generator) -> None:
        """Start an episode: robots at ``positions`` (N, 2) [m], each within the
        tolerance of a distinct free coarse-cell centre (place them with ``snap``).

        Raises
        ------
        CoordinationError
            A robot off the coarse graph or too far from its cell centre, two robots in
            one cell, malformed positions, ``rng`` not a Generator.
        """
        if not isinstance(rng, np.random.Generator):
            raise CoordinationError(f"rng must be a numpy Generator, got "
                                    f"{type(rng).__name__}")
        g = self.prepare(fleet_map)
        pos = np.asarray(positions, dtype=np.float64)
        if pos.ndim != 2 or pos.shape[1] != 2 or pos.shape[0] < 1 or \
                not np.isfinite(pos).all():
            raise CoordinationError(f"positions must be a finite (N, 2) array of world "
                                    f"(x, y) [m] with N >= 1, got shape {pos.shape}")
        n = pos.shape[0]
        start = np.empty(n, dtype=np.int32)
        for i in range(n):
            v = g.vertex_of(pos[i])
            if v < 0:
                raise CoordinationError(
                    f"robot {i} at {tuple(pos[i].round(3).tolist())} is off the coarse "
                    f"graph (spawn it at snap(position))")
            d = float(np.hypot(*(pos[i] - g.centres[v])))
            if d > g.tolerance:
                raise CoordinationError(
                    f"robot {i} is {d:.3f} m from the centre of its coarse cell "
                    f"{tuple(g.graph.cells[v].tolist())}, more than the tracking tolerance "
                    f"{g.tolerance:.3f} m (spawn it at snap(position))")
            start[i] = v
        uniq, counts = np.unique(start, return_counts=True)
        if (counts > 1).any():
            v = uniq[np.argmax(counts > 1)]
            who = np.nonzero(start == v)[0].tolist()
            raise CoordinationError(f"robots {who} are in one coarse cell "
                                    f"{tuple(g.graph.cells[v].tolist())}")
        self._n = n
        self._fm_radius = float(fleet_map.robot_radius) + self.options.margin
        self._oracle = DistanceOracle(g, self.options.oracle)
        n_v = g.n_cells
        o = self.options
        self.adg = DependencyGraph(g.centres, start, g.tolerance,
                                   capacity=4 * n * (o.horizon + o.batch + 2),
                                   ahead=o.release)
        self._conf = start.copy()
        self._goal_v = start.copy()  # the goals PIBT plans for (see _assign_goals)
        self._req = np.full(n, -1, dtype=np.int64)  # the goal asked for, -1: park
        self._park = start.astype(np.int64)  # where a parked robot rests
        self._req_order = np.zeros(n, dtype=np.int64)
        self._n_requests = 0
        self._goals_dirty = False
        self._owner: dict[int, int] = {}
        self._nearest: dict[int, NDArray[np.intp]] = {}
        self._goal_owner = np.full(n, -1, dtype=np.int64)
        self._dist = np.empty((n, n_v), dtype=np.int32)
        for i in range(n):
            self._dist[i] = self._key_row(int(start[i]))
        self._pinned = np.zeros(n, dtype=bool)
        self._starving = np.zeros(n, dtype=bool)
        self._budget = np.zeros(n, dtype=np.int32)
        self._moved_at = np.zeros(n)  # [s] when each robot last completed a visit
        self._cur_seen = self.adg.cur.copy()
        self._t_last = -np.inf
        # the last extension moved no robot that needed it: [s] when, else None
        self._need_progress: float | None = None
        self._prio = np.empty(n, dtype=np.float64)
        initial_priorities(self._dist, self._conf, self._prio)
        self._rng_state = np.array([int(rng.integers(1, 2**63 - 1))], dtype=np.uint64)
        # scratch of the planning kernel
        self._occ_now = np.full(n_v, -1, np.int32)
        self._occ_next = np.full(n_v, -1, np.int32)
        self._q_to = np.full(n, -1, np.int32)
        self._cand = np.empty((n, 5), np.int32)
        self._ckey = np.empty((n, 5), np.float64)
        self._nxt = np.empty(n, np.int32)
        self._mark = np.empty(n, np.int8)
        self._heads = np.empty(n, np.int32)
        self._blocks = np.empty(n_v + n, np.int32)
        self._waypoints: list[NDArray[np.float64]] | None = None
        self._seen: tuple[bytes, bytes] | None = None
        self._closed = np.zeros(n_v, dtype=bool)  # the keep-out cells (keep_out)
        self._closed_ids = np.zeros(0, dtype=np.int32)
        self._no_cells = self._closed_ids
        self._blocked = np.zeros(n_v, dtype=bool)  # under an agent's body (keep_out)
        self._blocked_ids = self._no_cells
        self._at_rest = np.zeros(n, dtype=bool)
        self._may_swap = np.ones(n, dtype=bool)  # recall may send it back a cell
        self._keep_dirty = False
        self._keep_t = -np.inf
        self._caps = np.zeros((0, 5))
        self.stats = {"extensions": 0, "steps": 0, "rotations_redone": 0,
                      "rotations_cancelled": 0, "recalled": 0,
                      "off_track_ticks": 0, "planning_ms_total": 0.0}

    # ---------------------------------------------------------------------- keep_out
    def keep_out(self, capsules: ArrayLike | None, at_rest: ArrayLike | None = None,
                 solid: ArrayLike | None = None) -> None:
        """Where people and forklifts drive next, for the plan to keep robots out of
        their way (with ``replan``; they are not on the grid otherwise).

        ``capsules`` (K, 5): ``(x0, y0, x1, y1, radius)`` [m], an agent's footprint
        swept along its next few metres (None or K = 0: none). A coarse cell whose
        centre lies within ``radius + robot_radius + tolerance`` of one is *closed*: no
        robot is planned to end a step there, and one on it is planned off it. A robot
        flagged in ``at_rest`` (N,) (standing still) whose released visits lead into a
        closed cell gets back those it has not entered, so that it can be planned out
        of the agent's way (a robot at rest stays within the tolerance of what it
        keeps). ``solid`` (M, 5): the agents' bodies now, rectangles ``(x, y, heading,
        half_length, half_width)`` [m, rad]; a cell whose centre lies within
        ``robot_radius + tolerance`` of one is *blocked*: no robot is planned into it,
        not even one leaving a closed cell, whose way out goes around blocked cells
        (N = 10, 10 people, seed 1015: a robot standing within reach of a forklift's
        corners, so that the forklift could not turn, was planned out through the
        forklift's side). Used from the next ``update`` on.

        Raises
        ------
        CoordinationError
            Malformed capsules or ``at_rest``, or called before ``reset``.
        """
        g = self._need_grid()
        if self._n == 0:
            raise CoordinationError("call reset(fleet_map, positions, rng) first")
        caps = np.zeros((0, 5)) if capsules is None else np.asarray(capsules, np.float64)
        if caps.ndim != 2 or caps.shape[1] != 5 or not np.isfinite(caps).all() or \
                (caps[:, 4] < 0).any():
            raise CoordinationError(f"capsules must be a finite (K, 5) array of (x0, y0, "
                                    f"x1, y1, radius >= 0) [m], got shape {caps.shape}")
        rest = np.zeros(self._n, bool) if at_rest is None else np.asarray(at_rest)
        if rest.shape != (self._n,):
            raise CoordinationError(f"at_rest must have shape ({self._n},), got "
                                    f"{rest.shape}")
        self._at_rest = rest.astype(bool)
        closed = np.empty(g.n_cells, dtype=bool)
        capsule_cells(g.centres, np.ascontiguousarray(caps), len(caps),
                      float(self._fm_radius) + g.tolerance, closed)
        if not np.array_equal(closed, self._closed):
            self._closed = closed
            self._closed_ids = np.flatnonzero(closed).astype(np.int32)
            self._keep_dirty = True
        self._caps = caps
        sol = np.zeros((0, 5)) if solid is None else np.asarray(solid, np.float64)
        if sol.ndim != 2 or sol.shape[1] != 5 or not np.isfinite(sol).all() or \
                (sol[:, 3:] < 0).any():
            raise CoordinationError(f"solid must be a finite (M, 5) array of (x, y, "
                                    f"heading, half_length, half_width >= 0), got shape "
                                    f"{sol.shape}")
        blocked = np.empty(g.n_cells, dtype=bool)
        rect_cells(g.centres, np.ascontiguousarray(sol), len(sol),
                   float(self._fm_radius) + g.tolerance, blocked)
        if not np.array_equal(blocked, self._blocked):
            self._blocked = blocked
            self._blocked_ids = np.flatnonzero(blocked).astype(np.int32)
            self._keep_dirty = True

    # ---------------------------------------------------------------------- set_goal
    def set_goal(self, robot: int, goal: ArrayLike | None) -> None:
        """Give ``robot`` a new goal: world ``(x, y)`` [m] inside a free coarse cell (its
        centre: ``snap``), or None to park where its plan ends. Used from the next
        extension of the plan on.

        Raises
        ------
        CoordinationError
            A bad robot index, a goal off the coarse graph or unreachable.
        """
        g = self._need_grid()
        if self._n == 0:
            raise CoordinationError("call reset(fleet_map, positions, rng) first")
        if isinstance(robot, bool) or not isinstance(robot, (int, np.integer)) or \
                not 0 <= robot < self._n:
            raise CoordinationError(f"robot must be an int in [0, {self._n}), got {robot!r}")
        i = int(robot)
        if goal is None:
            if self._req[i] < 0:
                return
            self._req[i] = -1
            self._park[i] = int(self._conf[i])
        else:
            v = g.vertex_of(goal)
            if v < 0:
                raise CoordinationError(
                    f"robot {i}: goal {tuple(np.asarray(goal, float).round(3).tolist())} is "
                    f"off the coarse graph (place task spots at snap(position))")
            if v == self._req[i]:
                return
            if self._oracle.row(v)[self._conf[i]] < 0:
                raise CoordinationError(f"robot {i}: goal cell "
                                        f"{tuple(g.graph.cells[v].tolist())} cannot be "
                                        f"reached from its cell")
            self._req[i] = v
            # a new task starts at the bottom of PIBT's priorities' integer part
            self._prio[i] = self._prio[i] - np.floor(self._prio[i])
        self._n_requests += 1
        self._req_order[i] = self._n_requests
        self._goals_dirty = True

    def _key_row(self, goal: int) -> NDArray[np.int32]:
        """PIBT's row for ``goal``: the distance, and with ``straight`` the distance
        times ``_STRAIGHT`` plus the row offset to the goal (capped), so that of two
        moves that both get one step closer PIBT takes the one that closes the row gap
        first: L-shaped paths with few turns instead of staircases (the grid graph is
        bipartite, so neighbours never tie on distance and nothing else changes)."""
        row = self._oracle.row(goal)
        if not self.options.straight:
            return row
        cells = self.grid.graph.cells
        dy = np.minimum(np.abs(cells[:, 0] - cells[goal, 0]), _STRAIGHT - 1)
        return np.where(row >= 0, row * _STRAIGHT + dy, -1).astype(np.int32)

    def _assign_goals(self) -> None:
        """The goals PIBT plans for. A goal cell asked for by several robots has one
        owner: it stays the owner while it asks for that cell, unless another asker's
        plan ends ``_HANDOVER`` steps nearer to it; a new owner is the asker whose plan
        ends nearest to it. A parked robot keeps its cell unless it is someone's
        goal. The others wait at the nearest cells nobody else has, in the order they
        asked. (Two robots with one goal would otherwise push each other off it in turn
        for ever: PIBT drops the priority of a robot on its goal.)"""
        n = self._n
        taken = np.zeros(self.grid.n_cells, dtype=bool)
        eff = np.full(n, -1, dtype=np.int64)
        order = np.argsort(self._req_order, kind="stable").tolist()
        askers: dict[int, list[int]] = {}
        for i in order:
            if self._req[i] >= 0:
                askers.setdefault(int(self._req[i]), []).append(i)
        owners: dict[int, int] = {}
        for v, who in askers.items():
            o = self._owner.get(v, -1)
            row = self._oracle.row(v)
            near = min(who, key=lambda i: (int(row[self._conf[i]]), who.index(i)))
            if o not in who or \
                    int(row[self._conf[near]]) + _HANDOVER <= int(row[self._conf[o]]):
                o = near
            owners[v] = o
            taken[v] = True
            eff[o] = v
        self._owner = owners
        waiting = [(i, int(self._req[i])) for i in order
                   if self._req[i] >= 0 and owners[int(self._req[i])] != i]
        for i in order:
            if self._req[i] < 0:
                v = int(self._park[i])
                if taken[v]:
                    waiting.append((i, v))
                else:
                    taken[v] = True
                    eff[i] = v
        for i, v in waiting:
            order = self._nearest.get(v)
            if order is None:  # the cells by distance from v (ties: lower id)
                row = self._oracle.row(v)
                order = np.flatnonzero(row >= 0)
                order = order[np.argsort(row[order], kind="stable")]
                self._nearest[v] = order
            w = int(order[np.argmin(taken[order])])
            taken[w] = True
            eff[i] = w
        for i in np.flatnonzero(eff != self._goal_v).tolist():
            self._goal_v[i] = eff[i]
            self._dist[i] = self._key_row(int(eff[i]))
        self._goal_owner = np.array([owners.get(int(v), -1) if v >= 0 else -1
                                     for v in self._req], dtype=np.int64)
        self._goals_dirty = False

    # ------------------------------------------------------------------------ update
    def update(self, positions: ArrayLike, t: float) -> Directives:
        """One env tick: read the robots' positions (N, 2) [m], mark the visits they
        completed, release what the dependency graph allows, extend the plan when a robot
        runs out of it, and say what each robot may do now.

        Raises
        ------
        CoordinationError
            Malformed positions, or called before ``reset``.
        """
        g = self._need_grid()
        if self._n == 0:
            raise CoordinationError("call reset(fleet_map, positions, rng) first")
        pos = np.asarray(positions, dtype=np.float64)
        if pos.shape != (self._n, 2) or not np.isfinite(pos).all():
            raise CoordinationError(f"positions must be a finite ({self._n}, 2) array, got "
                                    f"shape {pos.shape}")
        adg = self.adg
        adg.track(pos)
        self._watch_stalls(float(t))
        ms = 0.0
        t0 = time.perf_counter()
        planned = self._goals_dirty
        if planned:
            self._need_progress = None
        if self.options.replan:
            keep = self._keep_dirty and self._t_last - self._keep_t >= _KEEP_OUT_S
            steps = self.options.batch if planned or keep or self._replan_wanted() else 0
            if steps:
                adg.drop_unreleased()
                if keep:
                    self._keep_dirty = False
                    self._keep_t = self._t_last
                    self._need_progress = None
                if len(self._closed_ids) and self._at_rest.any():
                    self.stats["recalled"] += adg.recall(pos, self._at_rest, self._closed,
                                                         self._may_swap, self._blocked)
                    self._cur_seen[:] = adg.cur  # a visit sent back is no completion
                self._conf[:] = adg.end_cells
                if planned:
                    self._assign_goals()
                _, left, _ = adg.pending(self.options.min_pending)
                self._starving = (left < self.options.min_pending) & \
                    (self._conf != self._goal_v)
        else:
            if planned:
                self._assign_goals()
            steps = self._steps_wanted()
        if steps:
            self._extend(steps)
            adg.track(pos)
        if planned or steps:
            ms = (time.perf_counter() - t0) * 1e3
            self.stats["planning_ms_total"] += ms
        self.stats["off_track_ticks"] += int(adg.off_track.sum())
        seen = (adg.cur.tobytes(), adg.rel.tobytes())
        if self._waypoints is None or seen != self._seen:
            cells, ends = adg.released()
            self._waypoints = np.split(g.centres[cells], ends[:-1])
            self._seen = seen
        hold = adg.cur == adg.rel
        waiting = adg.waiting_for.copy()
        # a robot resting beside a goal another robot owns waits for that robot
        beside = hold & (waiting < 0) & (self._goal_owner >= 0) & \
            (self._goal_owner != np.arange(self._n))
        waiting[beside] = self._goal_owner[beside]
        return Directives(list(self._waypoints), hold, waiting, ms)

    def _watch_stalls(self, t: float) -> None:
        """Pin the robots that completed no planned visit for ``stall`` seconds; unpin
        those that have driven all theirs."""
        adg = self.adg
        self._t_last = t = max(t, self._t_last)
        done = adg.cur != self._cur_seen
        if done.any():
            self._may_swap[done] = True
            self._moved_at[done] = t
            self._cur_seen[done] = adg.cur[done]
            self._need_progress = None
        has = adg.v_next_robot[adg.cur] >= 0
        self._moved_at[~has] = t
        pinned = has & (self._pinned | (t - self._moved_at >= self.options.stall))
        if not np.array_equal(pinned, self._pinned):
            self._need_progress = None
        self._pinned = pinned

    def _replan_wanted(self) -> bool:
        """With ``replan``: a robot has fewer than ``min_pending`` planned moves left and
        its plan does not end on its goal; not after a replan that gave no such robot a
        move, until a visit is completed, a goal changes or ``_RETRY_S`` has passed."""
        if self._need_progress is not None and \
                self._t_last - self._need_progress < _RETRY_S:
            return False
        _, left, _ = self.adg.pending(self.options.min_pending)
        self._starving = (left < self.options.min_pending) & (self._conf != self._goal_v)
        return bool(self._starving.any())

    def _steps_wanted(self) -> int:
        """Coarse steps to plan now: ``batch`` when a robot has fewer than
        ``min_pending`` planned moves left and its plan does not end on its goal, fewer
        if the plan would run more than ``horizon`` steps ahead of the slowest robot
        that is not pinned. None after an extension that gave no such robot a move,
        until a visit is completed, a goal changes, a robot is pinned or unpinned, or
        ``_RETRY_S`` has passed.

        (Before pinning, one robot stopped for a person stopped the whole fleet once the
        plan was ``horizon`` steps ahead of it: N = 10, 10 people, seed 1000: every other
        robot held, with nothing planned, from t = 27 s.)"""
        if self._need_progress is not None and \
                self._t_last - self._need_progress < _RETRY_S:
            return 0
        one, left, next_t = self.adg.pending(self.options.min_pending)
        starving = (left < self.options.min_pending) & (self._conf != self._goal_v)
        if not starving.any():
            return 0
        lag = np.where(one & ~self._pinned, self.adg.t_end - (next_t - 1), 0)
        room = self.options.horizon - int(lag.max())
        self._starving = starving
        return max(0, min(self.options.batch, room))

    def _extend(self, steps: int) -> None:
        g = self.grid
        out = np.empty((steps, self._n), np.int32)
        count_pending(self.adg.cur, self.adg.v_next_robot, self.options.horizon,
                      self._budget)
        np.subtract(self.options.horizon, self._budget, out=self._budget)
        before = self._conf.copy()
        if self.options.replan:
            waited = self._t_last - self._moved_at
            late = waited >= _LATE_S
            if late.any():  # the longest waiting first
                top = float(self._prio[~late].max()) if (~late).any() else 0.0
                self._prio[late] = np.maximum(self._prio[late], top + waited[late])
        dist, goal_v = self._dist, self._goal_v
        closed = self._closed_ids if self.options.replan else self._no_cells
        blocked = self._blocked_ids if self.options.replan else self._no_cells
        if len(closed):
            inside = self._closed[self._conf]
            if inside.any():  # they head for the nearest cell that is not closed
                row = np.empty(g.n_cells, np.int32)
                src = np.empty(g.n_cells, np.int32)
                escape_row(g.graph.nbr, g.graph.deg, self._closed, self._blocked, row,
                           src, np.empty(g.n_cells, np.int32))
                inside &= src[self._conf] >= 0  # else enclosed: as before
                dist = dist.copy()
                dist[inside] = row
                goal_v = goal_v.copy()
                goal_v[inside] = src[self._conf[inside]]
        redone, cancelled = plan_steps(
            steps, g.graph.nbr, g.graph.deg, dist, goal_v, self._conf,
            self._prio, self._rng_state, self.options.swap, out, self._occ_now,
            self._occ_next, self._q_to, self._cand, self._ckey, self._nxt, self._mark,
            self._heads, self._blocks, self.options.rotation_retries, self._budget,
            closed, self._closed, blocked)
        if not (out != before)[:, self._starving].any():
            self._need_progress = self._t_last
        self.adg.append(out)
        self.stats["extensions"] += 1
        self.stats["steps"] += steps
        self.stats["rotations_redone"] += int(redone)
        self.stats["rotations_cancelled"] += int(cancelled)

    # ------------------------------------------------------------------------ views
    def planned_path(self, robot: int) -> NDArray[np.float64]:
        """Centres [m] of ``robot``'s visits from its current cell to the end of the plan
        (released or not), for rendering."""
        return self._need_grid().centres[self.adg.chain(int(robot))]

    @property
    def plan_end(self) -> NDArray[np.int32]:
        """Vertex of every robot at the end of the plan."""
        return self._conf.copy()
