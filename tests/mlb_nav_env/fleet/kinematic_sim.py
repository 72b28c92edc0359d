"""A kinematic harness for the coordination, without the env.

Point robots (discs of the fleet map's radius) follow the waypoints the coordinator
releases: each tick a robot moves along its released polyline at a random speed, drops
its move with probability ``drop``, stands still for a few seconds now and then
(``stall_rate``), and keeps a random lateral offset below the coordinator's tracking
tolerance. Discs are checked against each other and the fine obstacle grid at every
substep. A robot held for ``deadlock_s`` of simulated time without progress while it
waits for nobody, or for a robot stuck as long, is a deadlock. Reaching a goal (the
goal cell's centre within the tolerance) completes a task; the robot dwells, then draws
a new goal cell.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numba import njit

from mlb_nav_env.fleet.coordination import FleetMap


@njit(cache=True)
def _advance(pos, pts, ends, moving, step, lat, tol):  # pragma: no cover - compiled
    """Move each robot ``step[i]`` [m] along its polyline ``pts[ends[i-1]:ends[i]]``
    from its projection, then offset it sideways by ``lat[i]`` (|lat| < tol)."""
    n = pos.shape[0]
    a = 0
    for i in range(n):
        b = ends[i]
        if not moving[i] or b - a == 0:
            a = b
            continue
        px = pos[i, 0]
        py = pos[i, 1]
        if b - a == 1:
            dx = pts[a, 0] - px
            dy = pts[a, 1] - py
            d = np.hypot(dx, dy)
            f = min(1.0, step[i] / d) if d > 0 else 0.0
            pos[i, 0] = px + f * dx
            pos[i, 1] = py + f * dy
            a = b
            continue
        # projection: the closest point over the segments
        best = 1e300
        bs = a
        bt = 0.0
        for s in range(a, b - 1):
            ax, ay = pts[s, 0], pts[s, 1]
            ux, uy = pts[s + 1, 0] - ax, pts[s + 1, 1] - ay
            ll = ux * ux + uy * uy
            t = ((px - ax) * ux + (py - ay) * uy) / ll
            t = min(1.0, max(0.0, t))
            ex, ey = ax + t * ux - px, ay + t * uy - py
            d2 = ex * ex + ey * ey
            if d2 < best - 1e-12:
                best = d2
                bs = s
                bt = t
        # walk forward
        rem = step[i]
        s = bs
        t = bt
        while True:
            ux, uy = pts[s + 1, 0] - pts[s, 0], pts[s + 1, 1] - pts[s, 1]
            ln = np.hypot(ux, uy)
            left = (1.0 - t) * ln
            if rem < left or s == b - 2:
                t = min(1.0, t + rem / ln)
                break
            rem -= left
            s += 1
            t = 0.0
        ux, uy = pts[s + 1, 0] - pts[s, 0], pts[s + 1, 1] - pts[s, 1]
        ln = np.hypot(ux, uy)
        qx = pts[s, 0] + t * ux
        qy = pts[s, 1] + t * uy
        off = max(-0.95 * tol, min(0.95 * tol, lat[i]))
        pos[i, 0] = qx - off * uy / ln
        pos[i, 1] = qy + off * ux / ln
        a = b


@njit(cache=True)
def _min_gap(pos):  # pragma: no cover - compiled
    """The smallest centre distance over all pairs and the pair."""
    n = pos.shape[0]
    best = 1e300
    bi = -1
    bj = -1
    for i in range(n):
        for j in range(i + 1, n):
            d = np.hypot(pos[i, 0] - pos[j, 0], pos[i, 1] - pos[j, 1])
            if d < best:
                best = d
                bi = i
                bj = j
    return best, bi, bj


@njit(cache=True)
def _obstacle_hits(pos, radius, blocked, res, ox, oy):  # pragma: no cover - compiled
    """Robots whose disc touches a blocked fine cell or leaves the grid."""
    h, w = blocked.shape
    hits = np.zeros(pos.shape[0], np.bool_)
    for i in range(pos.shape[0]):
        px, py = pos[i, 0], pos[i, 1]
        if px - radius < ox or py - radius < oy or px + radius > ox + w * res or \
                py + radius > oy + h * res:
            hits[i] = True
            continue
        c0 = max(int((px - radius - ox) / res) - 1, 0)
        c1 = min(int((px + radius - ox) / res) + 1, w - 1)
        r0 = max(int((py - radius - oy) / res) - 1, 0)
        r1 = min(int((py + radius - oy) / res) + 1, h - 1)
        for r in range(r0, r1 + 1):
            for c in range(c0, c1 + 1):
                if blocked[r, c]:
                    x0 = ox + c * res
                    y0 = oy + r * res
                    dx = max(0.0, x0 - px, px - (x0 + res))
                    dy = max(0.0, y0 - py, py - (y0 + res))
                    if dx * dx + dy * dy < radius * radius:
                        hits[i] = True
    return hits


@dataclass
class SimReport:
    """What a run found. ``overlaps``: substeps with two discs overlapping;
    ``obstacle_hits``: robot-substeps touching an obstacle; ``deadlocks``: robots held
    without progress for ``deadlock_s`` while waiting for nobody or for a robot stuck as
    long; ``longest_stall_s``: the longest time a robot made no progress (its own
    stalls aside); ``completions``: goals reached per robot."""

    overlaps: int = 0
    obstacle_hits: int = 0
    min_gap: float = np.inf
    deadlocks: int = 0
    longest_stall_s: float = 0.0
    completions: np.ndarray = field(default_factory=lambda: np.zeros(0, int))
    off_track_ticks: int = 0
    ticks: int = 0
    planning_ms: list = field(default_factory=list)
    first_overlap: tuple | None = None


class KinematicSim:
    """Run a coordinator with randomly delayed kinematic robots.

    Parameters
    ----------
    coordinator : Coordinator
        A ``"mapf"`` coordinator (it needs ``prepare`` and ``grid`` for the spawns).
    fleet_map : FleetMap
    n_robots : int
    seed : int
    drop : float
        Probability that a robot drops its move on a tick.
    speed : tuple of float
        Range [m/s] of each tick's random speed.
    stall_rate : float
        Probability per tick that a robot starts standing still for 1-5 s.
    dwell : tuple of float
        Range [s] of the dwell at a goal.
    dt : float
        Tick [s]; ``substeps`` discs checks per tick.
    """

    def __init__(self, coordinator, fleet_map: FleetMap, n_robots: int, seed: int, *,
                 drop: float = 0.3, speed: tuple[float, float] = (0.1, 1.5),
                 stall_rate: float = 0.002, dwell: tuple[float, float] = (0.0, 1.0),
                 dt: float = 0.1, substeps: int = 4, deadlock_s: float = 30.0) -> None:
        self.c = coordinator
        self.fm = fleet_map
        self.n = n_robots
        self.rng = np.random.default_rng(seed)
        self.drop, self.speed, self.stall_rate, self.dwell = drop, speed, stall_rate, dwell
        self.dt, self.substeps, self.deadlock_s = dt, substeps, deadlock_s
        grid = coordinator.prepare(fleet_map)
        self.grid = grid
        cells = self.rng.choice(grid.n_cells, size=n_robots, replace=False)
        self.pos = grid.centres[cells].copy()
        self.tol = grid.tolerance
        coordinator.reset(fleet_map, self.pos.copy(), np.random.default_rng(seed + 1))
        self.goal = np.full(n_robots, -1)
        for i in range(n_robots):
            self._new_goal(i)
        self.lat = self.rng.uniform(-0.9, 0.9, n_robots) * self.tol
        self.stall_until = np.zeros(n_robots)
        self.dwell_until = np.full(n_robots, -1.0)
        self.t = 0.0

    def _new_goal(self, i: int) -> None:
        g = int(self.rng.integers(self.grid.n_cells))
        self.goal[i] = g
        self.c.set_goal(i, self.grid.centres[g])

    def run(self, seconds: float) -> SimReport:
        rep = SimReport(completions=np.zeros(self.n, int))
        fm = self.fm
        blocked = np.ascontiguousarray(fm.blocked)
        last_progress = np.zeros(self.n)
        last_wp = [None] * self.n
        worst = np.zeros(self.n)
        dead = np.zeros(self.n, dtype=bool)
        r = fm.robot_radius
        for _ in range(round(seconds / self.dt)):
            d = self.c.update(self.pos.copy(), self.t)
            rep.ticks += 1
            rep.planning_ms.append(d.planning_ms)
            for i in range(self.n):
                first = tuple(d.waypoints[i][0]) if len(d.waypoints[i]) else None
                if first != last_wp[i] or self.dwell_until[i] >= 0:
                    last_progress[i] = self.t
                    last_wp[i] = first
            # goals reached: the goal centre is the robot's current cell and it is close
            for i in range(self.n):
                if self.dwell_until[i] >= 0:
                    if self.t >= self.dwell_until[i]:
                        self.dwell_until[i] = -1.0
                        self._new_goal(i)
                    continue
                gc = self.grid.centres[self.goal[i]]
                if np.hypot(*(self.pos[i] - gc)) <= self.tol:
                    rep.completions[i] += 1
                    self.dwell_until[i] = self.t + self.rng.uniform(*self.dwell)
            stalled = (self.rng.random(self.n) < self.stall_rate) & (self.stall_until <= self.t)
            self.stall_until[stalled] = self.t + self.rng.uniform(1.0, 5.0, stalled.sum())
            moving = (~d.hold) & (self.rng.random(self.n) >= self.drop) & \
                (self.stall_until <= self.t)
            step = self.rng.uniform(*self.speed, self.n) * self.dt / self.substeps
            self.lat = np.clip(self.lat + self.rng.normal(0, 0.2 * self.tol, self.n),
                               -0.9 * self.tol, 0.9 * self.tol)
            lens = np.array([len(w) for w in d.waypoints])
            pts = (np.concatenate(d.waypoints) if lens.sum() else np.zeros((0, 2)))
            ends = np.cumsum(lens)
            for _s in range(self.substeps):
                _advance(self.pos, pts, ends, moving, step, self.lat, self.tol)
                gap, a, b = _min_gap(self.pos)
                rep.min_gap = min(rep.min_gap, gap)
                if gap < 2 * r - 1e-9:
                    rep.overlaps += 1
                    if rep.first_overlap is None:
                        rep.first_overlap = (self.t, int(a), int(b), float(gap))
                hits = _obstacle_hits(self.pos, r, blocked, float(fm.resolution),
                                      float(fm.origin[0]), float(fm.origin[1]))
                rep.obstacle_hits += int(hits.sum())
            self.t += self.dt
            stall = self.t - last_progress
            # a robot stalled only by its own (harness) stall is not a deadlock
            stall[self.stall_until > self.t - self.deadlock_s] = 0.0
            np.maximum(worst, stall, out=worst)
            # deadlocked: stuck for deadlock_s, held, and waiting for nobody or for a
            # robot that is stuck too (waiting behind a robot that moves is only a wait;
            # a robot released this tick has not had the time to move yet)
            stuck = stall >= self.deadlock_s
            wf = d.waiting_for
            dead |= stuck & d.hold & ((wf < 0) | stuck[np.maximum(wf, 0)])
        rep.longest_stall_s = float(worst.max())
        rep.deadlocks = int(dead.sum())
        rep.off_track_ticks = int(self.c.stats["off_track_ticks"])
        return rep
