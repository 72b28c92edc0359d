"""The robot's navigation stack: its map knowledge, replanning and recovery behaviours.

:class:`Navigator` keeps a :class:`planners.LocalCostmap` (a costmap the lidar edits, with
a replanner that keeps MLB A*'s landmark tables) on what the robot knows, replans on it,
and runs the recovery behaviours when the robot is stuck. Pure numpy and numba; no
pygame, no env.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

import planners
from planners import Band, LocalCostmap

from ._kernels import agents as AK
from ._kernels import navigation as NK
from .config import EnvConfig, MapKnowledge
from .reference import ReferencePath, reference_from_result
from .scenes import Scene

__all__ = ["RECOVERIES", "NavStats", "Navigator"]


_START_SEARCH = 1.0  # [m] how far from the robot a passable start cell is looked for
_BLOCKED_INTERVAL = 0.3  # [s] at least between two replans for a blocked path
_ON_PATH = 0.3  # [m] closer to its path, a robot on an unchanged map needs no new plan
_GAIN = 0.01  # a periodic replan must be able to save this share of the rest of the plan
_PROGRESS_RADIUS = 0.5  # [m] the robot makes progress when it gets this far from where it was
_FAILING = 2.0  # [s] of replans failing in a row that call for a recovery
_CLEAR_RADIUS = 2.0  # [m] the first recovery keeps the marks within this of the robot
_ROTATE = 2.1  # [s] the second turns on the spot this long (about half a turn at 1.5 rad/s)
_BACKUP = 1.5  # [s] the third backs up this long at _BACKUP_SPEED
_BACKUP_SPEED = 0.2  # [m/s]
_BACKUP_ROOM = 0.5  # [m] free behind the robot (in its width) needed to back up
_BACKUP_STOP = 0.15  # [m] backing up stops when something behind gets this close
_WAIT = 3.0  # [s] the fourth stands still this long
_FACED = 0.1  # [rad] a backup without room behind first turns to within this of the room
_FACE_GAIN = 2.5  # [1/s] turn rate per heading error while it does
_CLOSE = 0.3  # [m] from the robot's edge: a later backup moves away from hits this close
_SHIFT = 0.2  # [m] the move along which that backup's way is judged
_SHIFT_ROOM = 0.35  # [m] free along that way (in the robot's width) that it needs
_AWAY_BACKUP = 4.0  # [s] that backup backs up at most this long (0.8 m)
#: Steady lidar marks (on cells not seen free shortly before: a shelf or pallet that was
#: there when the robot looked) last this many times ``mark_persistence`` (200 s at 5 s,
#: an episode's time limit): with partial knowledge a shelf forgotten after a minute sent
#: the robot back to it, round detours longer than that.
_STEADY_FACTOR = 40.0
_MOVED_IN = 2  # planners' local costmap: a mark on a cell seen free shortly before
_HOLD = 3.0  # [s] the robot waits at most this long for what moved into its way to go
_DETOUR = 1.25  # a new plan this many times the rest of the old one is a detour worth a wait
_DETOUR_CELLS = 20.0  # and at least this many cells of cost longer
_HOLD_AGAIN = 1.0  # [m] after a wait, the next one only this far from where it was
#: A periodic replan (the path open) switches to a new plan only when it saves this
#: share of the rest of the current one, and at least _SWITCH_CELLS of cost.
_SWITCH = 0.1
_SWITCH_CELLS = 20.0
_SAME_ROUTE = 1.5  # [m] a new plan this close to the current one is the same route
_SAME_STEP = 4  # [cells] of the new plan between the points compared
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
    ``mark_persistence`` seconds are cleared. A periodic replan on an open path keeps the
    current route unless its plan goes the same way (within 1.5 m) or saves 10 % of the
    rest of the current plan (and 20 cells of cost): plans only as cheap sent the robot
    from one route to another and back.

    With ``replanning`` and ``recovery``, a robot that has not moved 0.5 m from where it
    was for ``recovery_timeout`` seconds, or whose replans have failed for 2 s, starts a
    recovery behaviour, the next of :data:`RECOVERIES` each time (as Nav2's behaviour
    tree does): ``"clear"`` the lidar marks (and replan; the first of a stuck spell only
    those of things that moved in, but for what the robot sees now; later ones every
    mark farther than 2 m), ``"rotate"`` on the spot for 2.1 s, ``"backup"`` at 0.2 m/s
    for 1.5 s (when the lidar sees room behind; else, with room on another side, it first
    turns its back to it, from the second round of a stuck spell on with something
    within 0.3 m the side that takes it farthest from what is close, backing up to
    0.8 m; else it waits), ``"wait"`` 3 s; a backup after which the
    replans still fail waits at once, where it ended (a forklift turns only once the
    robot is out of its reach). While one runs, :attr:`command` holds the command the env
    applies instead of the controller's action; progress starts the order again.

    Parameters
    ----------
    config : EnvConfig
        Uses ``planner``, ``map_knowledge``, ``replanning``, ``replan_period``,
        ``replan_horizon``, ``obstacle_margin``, ``smoothing_threshold`` and the lidar
        settings.
    """

    def __init__(self, config: EnvConfig) -> None:
        self.config = config
        self.local: LocalCostmap | None = None
        self.stats = NavStats()
        #: The latest plans' polylines [m], oldest first (at most 8), for drawing.
        self.plans: list[NDArray[np.float64]] = []
        #: The incremental planner's search (D* Lite) kept over the episode, or None.
        self._incremental: Any = None
        self._cells: NDArray[np.int64] = np.zeros((0, 2), np.int64)
        self._arc_cells: NDArray[np.float64] = np.zeros(0)
        #: Cost of the plan from each of its cells to the goal.
        self._togo: NDArray[np.float64] = np.zeros(0)
        self._table: NDArray[np.float64] = np.zeros((0, 0))  # the floor's, (H W, L)
        self._values: NDArray[np.float64] = np.zeros(256)
        self._weights = (0.0, 0.0)
        self._goal: NDArray[np.float64] = np.zeros(2)
        self._last = 0.0
        self._repairs: _Timed | None = None
        self._checked = 0.0  # [s] when a periodic replan was last found not worth it
        self._movers_only = False  # every lidar mark is of a moving agent (see reset)
        #: The running recovery behaviour's name, or "".
        self.recovery = ""
        #: (speed action, turn action, reverse speed [m/s]) while a recovery drives the
        #: robot, else None.
        self.command: tuple[float, float, float] | None = None
        self._until = 0.0
        self._level = 0
        self._rounds = 0  # rounds of the recoveries begun since the last progress
        self._anchor = np.zeros(2)
        self._anchor_t = 0.0
        self._failing_since: float | None = None
        self._turn = 1.0
        self._face: float | None = None  # [rad] the heading a backup first turns to
        self._backup_s = _BACKUP  # [s] how long the backup of now backs up at most
        self._changes = 0  # cells changed since the last plan
        self._hold_since: float | None = None  # [s] waiting for a mover since then
        self._held_at: NDArray[np.float64] | None = None  # where the last wait was
        self._foot: NDArray[np.int64] = np.zeros((0, 2), np.int64)  # footprint cells
        self._foot_of: NDArray[np.float64] | None = None  # the agents they were sized for
        #: The recovery behaviours of the episode as they started: (t [s], name, x [m],
        #: y [m]), for drawing.
        self.events: list[tuple[float, str, float, float]] = []
        #: Time [s] of the last update.
        self.time = 0.0

    def reset(self, scene: Scene, base: planners.Costmap, landmarks: planners.Landmarks | None,
              start: NDArray[np.float64], goal: NDArray[np.float64],
              known_cells: NDArray[np.int64] | None = None) -> ReferencePath:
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
                                  cfg.inflation_at(scene.resolution), base=base,
                                  landmarks=landmarks,
                                  band=Band.INSCRIBED, margin=cfg.obstacle_margin)
        self.local.persistence = cfg.mark_persistence if cfg.mark_persistence > 0 else None
        # With static_only knowledge every pallet is known: a lidar mark off the known map
        # is a person or forklift, however still it stood when first seen (they stop
        # while the robot stands in their way). Such marks still last as long as steady
        # ones: at mark_persistence, seeds 999100, 999112, 999138, 999141 and 999199
        # (10 agents) went back to agents they had forgotten and timed out.
        self._movers_only = cfg.map_knowledge is MapKnowledge.STATIC_ONLY
        if self.local.persistence is not None:
            self.local.steady_persistence = _STEADY_FACTOR * self.local.persistence
        model = self.local.replanner.model
        self._values = model.cell_values(
            planners.Costmap(np.arange(256, dtype=np.uint8).reshape(1, -1))).ravel()
        self._weights = (0.5 * model.alpha, model.beta)
        table = getattr(landmarks, "table", None)
        self._table = (table if isinstance(table, np.ndarray) and table.ndim == 2
                       and table.dtype == np.float64 else np.zeros((known.size, 0)))
        self.stats = NavStats()
        self.plans = []
        self.recovery = ""
        self.command = None
        self._level = 0
        self._rounds = 0
        self._until = 0.0
        self._turn = 1.0
        self._face = None
        self._backup_s = _BACKUP
        self._anchor = np.asarray(start, dtype=np.float64)[:2].copy()
        self._anchor_t = 0.0
        self._failing_since = None
        self._changes = 0
        self._hold_since = None
        self._held_at = None
        self._foot_of = None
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
        self._checked = 0.0
        return path

    def update(self, t: float, pose: tuple[float, float, float], ranges: NDArray[np.float64],
               angles: NDArray[np.float64], arc: float, agents: Any = None,
               cross: float = 0.0) -> ReferencePath | None:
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
            changed = lc.track(*self._footprints(self._near_agents(pose, agents)))
        else:
            changed = lc.observe(pose, ranges, angles, cfg.lidar_range, t, checked=True)
        if not cfg.replanning:
            return None
        self._changes += changed
        self.time = t
        force = cfg.recovery and self._recover(t, pose, ranges, angles)
        since = t - self._last
        blocked = changed > 0 and since >= _BLOCKED_INTERVAL - 1e-9 and self._blocked_ahead(arc)
        period = cfg.replan_period - 1e-9
        due = (cfg.replan_period > 0 and since >= period
               and (abs(cross) > _ON_PATH or self._failing_since is not None
                    or (self._changes > 0 and (not cfg.replan_check or self._worth(t, pose,
                                                                                   arc)))))
        if not (blocked or due or force):
            return None
        if not force and cfg.recovery and self._holding(t, pose, arc, blocked):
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
        seconds = time.perf_counter() - t0 + self._repair_seconds()
        if (blocked and not force and cfg.recovery
                and self._detour_to_wait_out(t, pose, arc, result)):
            self.stats.replans += 1  # searched, not followed: the robot waits a little
            self.stats.blocked += 1
            self.stats.times.append(seconds)
            return None
        if (due and not (blocked or force) and abs(cross) <= _ON_PATH
                and self._keeps_route(pose, arc, result)):
            self._changes = 0  # searched, not followed: the current route is as good
            self.stats.replans += 1
            self.stats.times.append(seconds)
            return None
        self._changes = 0
        self.stats.replans += 1
        self.stats.blocked += int(blocked)
        self.stats.times.append(seconds)
        path = reference_from_result(result, start, self._goal, seconds)
        self._adopt(result, path)
        return path

    def _footprints(self, state: NDArray[np.float64] | None) -> tuple[NDArray[np.int64], int]:
        """The footprint cells (grown by half a cell) of the agents ``state`` (rows of
        :attr:`Agents.state`) in a buffer kept over the episode, and their count."""
        lc = self.local
        if state is None or len(state) == 0:
            return self._foot, 0
        if state is not self._foot_of:
            need = AK.footprint_capacity(state, 0.5 * lc.resolution, lc.resolution)
            if len(self._foot) < need:
                self._foot = np.zeros((need, 2), np.int64)
            self._foot_of = state
        h, w = lc.occupancy.shape
        n = AK.footprints_into(state, 0.5 * lc.resolution, lc.resolution, lc.origin[0],
                               lc.origin[1], h, w, self._foot)
        return self._foot, n

    def _recover(self, t: float, pose: tuple[float, float, float], ranges: NDArray[np.float64],
                 angles: NDArray[np.float64]) -> bool:
        """Run the recovery behaviours; True when a replan is due now (one just ended, or
        the marks were cleared)."""
        ax, ay = self._anchor
        if float(np.hypot(pose[0] - ax, pose[1] - ay)) > _PROGRESS_RADIUS:
            self._anchor, self._anchor_t = np.array(pose[:2]), t
            if not self.recovery:
                self._level = self._rounds = 0
        if self.recovery:
            if self.recovery == "backup" and self._face is not None:
                if abs(_wrap(self._face - pose[2])) > _FACED and t < self._until - 1e-9:
                    self.command = (-1.0, self._facing(pose), 0.0)  # turn its back first
                    return False
                self._face = None
                self._until, self.command = t + self._backup_s, (-1.0, 0.0, _BACKUP_SPEED)
            if self.recovery == "backup" and self._rear_gap(ranges, angles) < _BACKUP_STOP:
                self._until = t  # something behind: stop backing up (seed 777017, full)
            if t < self._until - 1e-9:
                return False
            ended = self.recovery
            self.recovery, self.command = "", None  # done: replan from here
            self._anchor, self._anchor_t = np.array(pose[:2]), t
            if ended == "backup" and self._failing_since is not None:
                # Still no path (an agent covers the goal or the way): stand off where
                # the backup left the robot rather than drive straight back (a forklift
                # waits to turn until the robot is out of reach of its corners: seed
                # 888023, 10 agents, full knowledge).
                self._start(t, pose, ranges, angles)
            return True
        stuck = t - self._anchor_t >= self.config.recovery_timeout - 1e-9
        failing = (self._failing_since is not None
                   and t - self._failing_since >= _FAILING - 1e-9)
        if not (stuck or failing):
            return False
        self._anchor, self._anchor_t = np.array(pose[:2]), t
        if failing:
            self._failing_since = t
        return self._start(t, pose, ranges, angles)

    def _start(self, t: float, pose: tuple[float, float, float], ranges: NDArray[np.float64],
               angles: NDArray[np.float64]) -> bool:
        """Start the next recovery behaviour; True when a replan is due now."""
        xy = np.array(pose[:2])
        name = RECOVERIES[self._level]
        self._level = (self._level + 1) % len(RECOVERIES)
        if self._level == 1:
            self._rounds += 1
        self._face = None
        self._backup_s = _BACKUP
        if name == "backup" and self._rear_gap(ranges, angles) < _BACKUP_ROOM:
            way = None
            if self._rounds >= 2:  # the recoveries keep failing: get out of reach first
                way = self._away(ranges, angles)
                if way is not None:
                    self._backup_s = _AWAY_BACKUP
            if way is None:
                way = self._roomiest(ranges, angles)
            if way is None:
                name = RECOVERIES[self._level]  # no room: wait instead
                self._level = (self._level + 1) % len(RECOVERIES)
            else:  # turn the robot's back that way first
                self._face = _wrap(pose[2] + way - math.pi)
        self.stats.recoveries[name] += 1
        self.events.append((t, name, float(xy[0]), float(xy[1])))
        if name == "clear":
            if (self._rounds == 1 and self.local.persistence is not None
                    and self.config.map_knowledge is not MapKnowledge.FULL):
                self.stats.cleared_marks += self._clear_moved(t, pose, ranges, angles)
            else:
                self.stats.cleared_marks += self.local.clear_beyond(xy, _CLEAR_RADIUS)
            return True
        self.recovery = name
        if name == "rotate":
            self._turn = -self._turn
            self._until, self.command = t + _ROTATE, (-1.0, self._turn, 0.0)
        elif name == "backup" and self._face is not None:
            self._until, self.command = t + _ROTATE, (-1.0, self._facing(pose), 0.0)
        elif name == "backup":
            self._until, self.command = t + self._backup_s, (-1.0, 0.0, _BACKUP_SPEED)
        else:
            self._until, self.command = t + _WAIT, (-1.0, 0.0, 0.0)
        return False

    def _facing(self, pose: tuple[float, float, float]) -> float:
        """The turn action towards the heading a backup first turns to."""
        err = _wrap(float(self._face) - pose[2])  # type: ignore[arg-type]
        return max(-1.0, min(1.0, _FACE_GAIN * err / self.config.max_turn_rate))

    def _clear_moved(self, t: float, pose: tuple[float, float, float],
                     ranges: NDArray[np.float64], angles: NDArray[np.float64]) -> int:
        """The first "clear" of a stuck spell: drop the marks of things that moved in
        (they go within seconds anyway) but for those the scan of now hits, and keep the
        steady ones (shelves and pallets the robot saw: forgetting them sent it 30 m back
        along an aisle to the pallet it had turned at, and back again, seed 888057 with
        10 agents and partial knowledge). A stuck spell that outlasts a round of the
        recoveries clears all marks beyond 2 m, as before. Returns the marks cleared."""
        lc = self.local
        before = lc.marks
        keep, steady = lc.persistence, lc.steady_persistence
        lc.persistence, lc.steady_persistence = 0.0, math.inf
        try:
            lc.observe(pose, ranges, angles, self.config.lidar_range, t, checked=True)
        finally:
            lc.persistence, lc.steady_persistence = keep, steady
        return max(before - lc.marks, 0)

    def _rear_gap(self, ranges: NDArray[np.float64], angles: NDArray[np.float64],
                  way: float = math.pi) -> float:
        """[m] from the robot's edge to the nearest lidar hit in the corridor it backs up
        along (its width and 5 cm each side), or that it would back up along with its back
        turned to ``way`` [rad from the heading]; inf when none. Max-range readings are no
        hits."""
        cfg = self.config
        hit = ranges < cfg.lidar_range - 1e-9
        rel = angles[hit] - way
        px = ranges[hit] * np.cos(rel)
        py = ranges[hit] * np.sin(rel)
        inside = (px > 0.0) & (np.abs(py) < cfg.robot_radius + 0.05)
        return float(px[inside].min()) - cfg.robot_radius if inside.any() else math.inf

    def _roomiest(self, ranges: NDArray[np.float64],
                  angles: NDArray[np.float64]) -> float | None:
        """The ray direction [rad from the heading] with the most room to back up along
        (at least :data:`_BACKUP_ROOM`; ties: the one nearest straight behind), or None."""
        best, best_key = None, (0.0, 0.0)
        for way in angles:
            gap = min(self._rear_gap(ranges, angles, float(way)), 2.0 * _BACKUP_ROOM)
            key = (gap, -abs(_wrap(float(way) - math.pi)))
            if gap >= _BACKUP_ROOM and key > best_key:
                best, best_key = float(way), key
        return best

    def _away(self, ranges: NDArray[np.float64],
              angles: NDArray[np.float64]) -> float | None:
        """With a lidar hit within :data:`_CLOSE` of the robot's edge: the ray direction
        [rad from the heading] with at least :data:`_SHIFT_ROOM` to back up along that
        takes the robot farthest from the hits in a move of :data:`_SHIFT`, when that
        gains on where it stands; else None. A forklift does not turn while the robot is
        within reach of its corners: the robot, a few cm too close and boxed in, stood
        beside it until the time was up (seed 999138, 10 agents, full knowledge)."""
        rr = self.config.robot_radius
        hit = ranges < self.config.lidar_range - 1e-9
        if not hit.any() or float(ranges[hit].min()) - rr >= _CLOSE:
            return None
        hx, hy = ranges[hit] * np.cos(angles[hit]), ranges[hit] * np.sin(angles[hit])
        best, best_d = None, float(ranges[hit].min()) + 1e-3
        for way in angles:
            if self._rear_gap(ranges, angles, float(way)) < _SHIFT_ROOM:
                continue
            d = float(np.hypot(hx - _SHIFT * math.cos(way), hy - _SHIFT * math.sin(way)).min())
            if d > best_d:
                best, best_d = float(way), d
        return best

    def _near_agents(self, pose: tuple[float, float, float],
                     agents: Any) -> NDArray[np.float64] | None:
        """With full knowledge: the state rows of the agents within ``replan_horizon`` of
        the robot (all of :attr:`Agents.state` when every one is). Agents farther away
        will have moved on by the time the robot gets there: in its map they sent it
        round the far way and back as they drove along its aisle (seed 777085, 10
        agents)."""
        if agents is None or len(agents) == 0:
            return None
        st = agents.state
        bound = np.hypot(agents.half_length, agents.half_width)
        near = np.hypot(st[:, 0] - pose[0], st[:, 1] - pose[1]) - bound <= (
            self.config.replan_horizon)
        return st if near.all() else np.ascontiguousarray(st[near])

    def _near_agents_cells(self, pose: tuple[float, float, float],
                           agents: Any) -> NDArray[np.int64]:
        """The cells :meth:`update` marks with full knowledge: the footprints of
        :meth:`_near_agents`, padded by half a cell."""
        cells, n = self._footprints(self._near_agents(pose, agents))
        return cells[:n].copy()

    def _holding(self, t: float, pose: tuple[float, float, float], arc: float,
                 blocked: bool) -> bool:
        """True while the robot waits for something that moved into its way (see
        :meth:`_detour_to_wait_out`): no replan until the wait ends or the way is
        open again."""
        if self._hold_since is None:
            return False
        if t - self._hold_since >= _HOLD - 1e-9 or not (blocked or self._blocked_ahead(arc)):
            self._hold_since = None  # over: replan now (the way is open, or detour)
            return False
        return True

    def _detour_to_wait_out(self, t: float, pose: tuple[float, float, float], arc: float,
                            result: planners.PlanResult) -> bool:
        """Should the robot wait instead of following ``result``, the plan made because
        its path ahead is blocked? Yes (and the wait starts) when the new plan is a long
        detour (1.25 times the rest of the current plan and 2 m more) and what blocks the
        path ahead moved in (lidar marks on cells seen free shortly before, any lidar mark
        with static_only knowledge, or the agents tracked with full knowledge) rather than
        a shelf or pallet: agents pause,
        turn and give way within seconds. At most :data:`_HOLD` seconds, once per place."""
        if self._hold_since is not None or len(self._cells) < 2:
            return False
        if self._incremental is not None:
            # Not with D* Lite: after such a wait one of its plans came out 6 % above
            # Dijkstra's on the robot's map (test_dynamic's optimality check, static_only);
            # not understood yet.
            return False
        xy = np.asarray(pose[:2], dtype=np.float64)
        if self._held_at is not None and float(np.hypot(*(xy - self._held_at))) < _HOLD_AGAIN:
            return False
        r, c = self._cell(xy)
        i = int(NK.nearest_from(self._cells, int(np.searchsorted(self._arc_cells, arc - 1.0)),
                                r, c))
        rest = float(self._togo[i])
        if result.cost < _DETOUR * rest + _DETOUR_CELLS:
            return False
        if not self._moved_in_ahead(arc):
            return False
        self._hold_since, self._held_at = t, xy
        return True

    def _keeps_route(self, pose: tuple[float, float, float], arc: float,
                     result: planners.PlanResult) -> bool:
        """Should a periodic replan keep the current plan rather than follow ``result``?
        Yes while the rest of the current plan is open and ``result`` saves less than
        :data:`_SWITCH` of its cost, or :data:`_SWITCH_CELLS`: a plan only as cheap as
        the current one sends the robot another way each time a mark expires and is
        seen again (seed 777252: two routes in turn for 200 s, 189 replans)."""
        if len(self._cells) < 2:
            return False
        xy = np.asarray(pose[:2], dtype=np.float64)
        r, c = self._cell(xy)
        i = int(NK.nearest_from(self._cells, int(np.searchsorted(self._arc_cells, arc - 1.0)),
                                r, c))
        if NK.blocked_between(self._cells, i, len(self._cells), self.local.costs):
            return False
        pr, pc = self._cells[i]
        rest = float(self._togo[i]) + max(abs(r - int(pr)), abs(c - int(pc))) * math.sqrt(2.0)
        if rest - result.cost >= max(_SWITCH * rest, _SWITCH_CELLS):
            return False
        # A plan along the same route (within _SAME_ROUTE of the rest of the current one
        # all the way) is taken: it smooths out a detour round what has gone since. Kept,
        # such an S-bend near a shelf corner took the robot into the corner (seed 888050,
        # 10 agents, static_only).
        new = np.asarray(result.path, dtype=np.int64)[::_SAME_STEP]
        old = self._cells[i:]
        far = (_SAME_ROUTE / self.local.resolution) ** 2
        for k in range(0, len(new), 64):
            d = ((new[k:k + 64, None, :] - old[None, :, :]) ** 2).sum(axis=2).min(axis=1)
            if (d > far).any():
                return True  # another way: keep the current route
        return False

    def _moved_in_ahead(self, arc: float) -> bool:
        """Is every impassable cell of the plan within ``replan_horizon`` ahead made so
        by marks of things that moved in (or by tracked agents), none of a steady one?
        With static_only knowledge every lidar mark counts as a mover: a person who stood
        in the one aisle to the goal, first seen standing, sent the robot round the
        warehouse and back until the time was up (seed 999149, 10 agents)."""
        lc = self.local
        costs = lc.costs
        h, w = costs.shape
        lo = int(np.searchsorted(self._arc_cells, arc - 0.5))
        hi = int(np.searchsorted(self._arc_cells, arc + self.config.replan_horizon))
        ahead = self._cells[max(lo, 1):hi + 1]
        bad = ahead[costs[ahead[:, 0], ahead[:, 1]] >= planners.INSCRIBED]
        if len(bad) == 0:
            return False
        rad = lc._added.inscribed_radius / lc.resolution  # [cells] the band's radius
        k = math.ceil(rad)
        dr, dc = np.mgrid[-k:k + 1, -k:k + 1]
        disc = dr * dr + dc * dc <= rad * rad
        kind = lc._lidar.reshape(h, w)
        tracked = lc._tracked.reshape(h, w)
        for br, bc in bad:
            r0, c0 = int(br) - k, int(bc) - k
            if r0 < 0 or c0 < 0 or r0 + 2 * k + 1 > h or c0 + 2 * k + 1 > w:
                return False
            win = (slice(r0, r0 + 2 * k + 1), slice(c0, c0 + 2 * k + 1))
            occ = lc.occupancy[win] & disc
            mover = (kind[win] > 0) if self._movers_only else (kind[win] == _MOVED_IN)
            moving = occ & (mover | (tracked[win] > 0))
            if not moving.any() or (occ & ~moving & ~lc.known[win]).any():
                return False
        return True

    def _search(self, start: NDArray[np.float64]) -> planners.PlanResult:
        """A plan from ``start`` [m] (or the nearest passable cell to it) to the goal."""
        lc = self.local
        cfg = self.config
        cell = self._passable_near(self._cell(start))
        lc.flush()  # the replanner's map is that of the last plan (see _worth_replanning)
        if self._incremental is not None:
            self._incremental.move_start(cell)
            return self._incremental.plan()
        return lc.replanner.plan(cell, self._cell(self._goal), cfg.planner,
                                 smoothing_threshold=cfg.smoothing_threshold)

    def _cell(self, xy: NDArray[np.float64]) -> tuple[int, int]:
        """The cell (row, col) holding ``xy`` [m] (as planners.world_to_cell)."""
        lc = self.local
        res = lc.resolution
        return (math.floor((float(xy[1]) - lc.origin[1]) / res),
                math.floor((float(xy[0]) - lc.origin[0]) / res))

    def _repair_seconds(self) -> float:
        """D* Lite's time spent taking in map changes since the last call."""
        if self._repairs is None:
            return 0.0
        s, self._repairs.seconds = self._repairs.seconds, 0.0
        return s

    def _passable_near(self, cell: tuple[int, int]) -> tuple[int, int]:
        costs = self.local.costs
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
        self._togo = NK.path_costs(self._cells, self.local.costs, self._values, *self._weights)
        self.plans = [*self.plans[-7:], path.points]

    def _worth(self, t: float, pose: tuple[float, float, float], arc: float) -> bool:
        """:meth:`_worth_replanning`, asked at most once a replan period."""
        if t - self._checked < self.config.replan_period - 1e-9:
            return False
        if self._worth_replanning(pose, arc):
            return True
        self._checked = t
        return False

    def _worth_replanning(self, pose: tuple[float, float, float], arc: float) -> bool:
        """Could a plan now be better than the rest of the current one? Yes when a cell
        of it ahead is impassable, or when a cell that opened since the last plan lies
        where a path through it could cost 1 % less than the rest of the plan (a lower
        bound: octile distances and the floor's landmark bounds, to it and from it to the
        goal; costs never fall below the floor's). Otherwise no path is 1 % cheaper than
        the rest of the plan (from its cells): the map only got costlier, or opened where
        that cannot pay."""
        a = self._arc_cells
        if len(a) == 0:
            return True
        lc = self.local
        costs = lc.costs
        h, w = costs.shape
        r, c = self._cell(np.asarray(pose[:2]))
        if not (0 <= r < h and 0 <= c < w):
            return True
        # The path cell nearest the robot, from a little behind its arc length on the
        # reference path (the cells' staircase is longer than the smoothed path).
        i = int(NK.nearest_from(self._cells, int(np.searchsorted(a, arc - 1.0)), r, c))
        if NK.blocked_between(self._cells, i, len(a), costs):
            return True
        pr, pc = self._cells[i]
        # The rest of the plan from the robot: its cost from cell i, and a bound on the
        # way from the robot's cell to it.
        rest = float(self._togo[i]) + max(abs(r - int(pr)), abs(c - int(pc))) * math.sqrt(2.0)
        gr, gc = self._cell(self._goal)
        cells, before = lc.pending()
        return bool(NK.cheaper_through(cells, len(cells), costs.reshape(-1), before, w,
                                       r * w + c, int(gr) * w + int(gc), self._table,
                                       rest * (1.0 - _GAIN)))

    def _blocked_ahead(self, arc: float) -> bool:
        """An impassable cell on the plan within ``replan_horizon`` of arc length ahead."""
        return bool(NK.blocked_ahead(self._cells, self._arc_cells, arc - 0.5,
                                     arc + self.config.replan_horizon, self.local.costs))


def _wrap(a: float) -> float:
    """``a`` [rad] wrapped into [-pi, pi)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


class _Timed:
    """Passes edits on to ``target`` and adds up the time they take."""

    def __init__(self, target: Any) -> None:
        self.target = target
        self.seconds = 0.0

    def update_cells(self, cells: NDArray[np.int64], values: NDArray[np.uint8]) -> None:
        t0 = time.perf_counter()
        self.target.update_cells(cells, values)
        self.seconds += time.perf_counter() - t0
