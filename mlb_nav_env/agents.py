"""Moving agents (people and forklifts) and pallets dropped at reset.

Each agent drives a closed, seeded route through the aisles: from a start to three
destinations and back (all among 16 anchor cells of its kind, fixed per scene), along
MLB A* paths planned for its own footprint (its own costmap; every leg planned once per
scene and kept), turning on the spot at corners, pausing 1 to 4 s at each
destination and stopping while the robot stands in its way. Routes cross aisles
wherever the destinations lie. Everything is drawn from the generator the caller passes
(the env's ``np_random``), so one seed gives one set of routes.

Pallets are the partially known part of the static map: rectangles placed at reset,
half of them on the robot's planned path (that is where they matter).
"""

from __future__ import annotations

import math
import weakref
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

import planners

from ._kernels import agents as AK
from .scenes import Scene

__all__ = ["AGENT_KINDS", "PALLET_SIZE", "AgentKind", "Agents", "place_pallets", "spawn_agents"]

#: Pallet footprint [m] (a EUR pallet with its load), (along x, along y) before rotation.
PALLET_SIZE = (1.2, 0.8)

_CLEAR_MARGIN = 0.15  # [m] agents keep this much more than their bounding radius from shelves
_DESTINATIONS = 3
_PAUSE = (1.0, 4.0)  # [s] at each destination
_LEG_TRIES = 12
_KEEP_AWAY = 1.0  # [m] between an agent's start footprint and the robot's start disc
_ROUTE_TRIES = 8
_ANCHORS = 16  # route anchors (starts and destinations) per kind of agent and scene
_ANCHOR_SEED = 16  # the anchors' draw is seeded once, so every process has the same


@dataclass(frozen=True)
class AgentKind:
    """A kind of moving agent.

    Attributes
    ----------
    name : str
        ``"person"`` or ``"forklift"``.
    shape : float
        ``SHAPE_DISC`` or ``SHAPE_RECT`` of the agent kernels.
    half_length, half_width : float
        [m]; a disc's radius twice.
    speeds : (float, float)
        Cruise speed range [m/s], drawn uniformly per agent.
    share : float
        Probability that an agent is of this kind.
    """

    name: str
    shape: float
    half_length: float
    half_width: float
    speeds: tuple[float, float]
    share: float

    @property
    def bound(self) -> float:
        """Radius [m] of the circle around the footprint."""
        return math.hypot(self.half_length, self.half_width) if self.shape else self.half_length


AGENT_KINDS = (
    AgentKind("person", AK.SHAPE_DISC, 0.3, 0.3, (0.3, 1.2), 0.6),
    AgentKind("forklift", AK.SHAPE_RECT, 0.9, 0.45, (0.5, 1.5), 0.4),
)


@dataclass(frozen=True, eq=False)
class Agents:
    """The moving agents of one episode, in the arrays the step kernel reads.

    Attributes
    ----------
    state : ndarray of float64, shape (N, N_AGENT)
        Pose, footprint, speed and route progress of each agent (a private schema of
        the agent kernels, read through the named properties); the kernel updates it in
        place.
    route_points : ndarray of float64, shape (M, 2)
        Every agent's closed route, one after another [m].
    route_pauses : ndarray of float64, shape (M,)
        Pause [s] at each route point.
    kinds : tuple of str
        Each agent's kind name.
    """

    state: NDArray[np.float64]
    route_points: NDArray[np.float64]
    route_pauses: NDArray[np.float64]
    kinds: tuple[str, ...]

    @classmethod
    def none(cls) -> Agents:
        """No agents (the static environment)."""
        return cls(np.zeros((0, AK.N_AGENT)), np.zeros((1, 2)), np.zeros(1), ())

    def __len__(self) -> int:
        return len(self.kinds)

    @property
    def xy(self) -> NDArray[np.float64]:
        """(N, 2) positions [m] (a copy)."""
        return self.state[:, [AK.A_X, AK.A_Y]]

    @property
    def heading(self) -> NDArray[np.float64]:
        """(N,) headings [rad] (a view)."""
        return self.state[:, AK.A_THETA]

    @property
    def travel_heading(self) -> NDArray[np.float64]:
        """(N,) [rad] the direction each agent drives in: its heading, or the opposite
        while it reverses."""
        st = self.state
        return st[:, AK.A_THETA] + np.where(st[:, AK.A_BACKWARDS] > 0, math.pi, 0.0)

    @property
    def half_length(self) -> NDArray[np.float64]:
        """(N,) [m] a disc's radius, half a rectangle's length along its heading."""
        return self.state[:, AK.A_HALF_LENGTH]

    @property
    def half_width(self) -> NDArray[np.float64]:
        """(N,) [m] a disc's radius, half a rectangle's width."""
        return self.state[:, AK.A_HALF_WIDTH]

    @property
    def is_disc(self) -> NDArray[np.bool_]:
        """(N,) True for a disc (a person), False for a rectangle (a forklift)."""
        return self.state[:, AK.A_SHAPE] == AK.SHAPE_DISC

    @property
    def cruise_speed(self) -> NDArray[np.float64]:
        """(N,) [m/s] the speed each agent drives its route at."""
        return self.state[:, AK.A_SPEED]

    @property
    def speed(self) -> NDArray[np.float64]:
        """(N,) [m/s] each agent's speed now (0 while it turns, pauses or waits)."""
        return self.state[:, AK.A_V]

    def route(self, i: int) -> NDArray[np.float64]:
        """Agent ``i``'s closed route, (K, 2) [m]."""
        a = self.state[i]
        return self.route_points[int(a[AK.A_ROUTE_START]) : int(a[AK.A_ROUTE_END]) + 1]

    def footprint_cells(self, resolution: float, origin: tuple[float, float],
                        shape: tuple[int, int], pad: float = 0.0) -> NDArray[np.int64]:
        """(row, col) of every cell whose centre lies inside some agent's footprint grown
        by ``pad`` [m] (one compiled pass over all agents)."""
        return AK.footprints(self.state, float(pad), float(resolution), float(origin[0]),
                             float(origin[1]), int(shape[0]), int(shape[1]))


class _KindMap:
    """One kind's costmap on one scene: cells its footprint may visit, a fixed set of
    anchor cells (the starts and destinations of routes) and the legs between them,
    planned once with MLB A* on first use and kept."""

    def __init__(self, scene: Scene, kind: AgentKind) -> None:
        blocked = scene.occupancy.astype(bool)
        self.inscribed = kind.bound + _CLEAR_MARGIN
        self.costmap = planners.Costmap.from_occupancy(
            blocked, resolution=scene.resolution, origin=scene.origin,
            inflation=planners.ThesisInflation(0, self.inscribed),
        )
        self.free = np.argwhere(self.costmap.costs == 0)
        # Anchors: a seeded draw (the same in every process), the same for every episode.
        pick = np.random.default_rng(_ANCHOR_SEED).permutation(len(self.free))[:_ANCHORS]
        self.anchors = self.free[np.sort(pick)]
        self._legs: dict[tuple, tuple[NDArray[np.float64], NDArray[np.int64]] | None] = {}
        self._replanner: planners.Replanner | None = None
        self.scene = scene

    def leg(self, i: int, j: int) -> tuple[NDArray[np.float64], NDArray[np.int64]] | None:
        """The leg from anchor ``i`` to anchor ``j``: its waypoints after the first [m]
        and the flat indices of the cells it passes; None when there is none. A leg is
        planned once per set of MLB A* search stages (uniform costs: the way back is the
        same leg reversed); other stages may pick another of the equal-cost paths, so a
        leg planned under them is not this process's episode."""
        key = (min(i, j), max(i, j), planners.active_search_stages())
        if key not in self._legs:
            self._legs[key] = self._plan(key[0], key[1])
        leg = self._legs[key]
        if leg is None:
            return None
        pts, cells = leg
        return (pts[1:], cells) if i < j else (pts[::-1][1:], cells[::-1])

    def _plan(self, i: int, j: int) -> tuple[NDArray[np.float64], NDArray[np.int64]] | None:
        if self._replanner is None:
            lm = planners.Landmarks.build(self.costmap, planners.CostModel.uniform())
            self._replanner = planners.Replanner(self.costmap, cost_model="uniform",
                                                 landmarks=lm)
        a, b = self.anchors[i], self.anchors[j]
        try:
            res = self._replanner.plan((int(a[0]), int(a[1])), (int(b[0]), int(b[1])),
                                       "mlb_astar")
        except (planners.NoPathError, planners.InvalidCellError):
            return None
        if len(res.waypoints) < 2:
            return None
        w = self.costmap.shape[1]
        cells = np.asarray(res.path, dtype=np.int64)
        pts = planners.cell_to_world(np.asarray(res.waypoints), self.scene.resolution,
                                     self.scene.origin).reshape(-1, 2)
        return pts, cells[:, 0] * w + cells[:, 1]


_KIND_MAPS: weakref.WeakKeyDictionary[Scene, dict[str, _KindMap]] = weakref.WeakKeyDictionary()


def _kind_map(scene: Scene, kind: AgentKind) -> _KindMap:
    maps = _KIND_MAPS.setdefault(scene, {})
    if kind.name not in maps:
        maps[kind.name] = _KindMap(scene, kind)
    return maps[kind.name]


def warm_routes(scene: Scene) -> None:
    """Build the agents' route maps of ``scene`` and plan every leg between their
    anchors now (else as the resets need them)."""
    for kind in AGENT_KINDS:
        km = _kind_map(scene, kind)
        for i in range(len(km.anchors)):
            for j in range(i + 1, len(km.anchors)):
                km.leg(i, j)


def spawn_agents(
    scene: Scene,
    n: int,
    rng: np.random.Generator,
    *,
    robot: tuple[float, float, float] | None = None,
    pallets: tuple[tuple[float, float, float, float], ...] = (),
) -> Agents:
    """``n`` agents with seeded routes on ``scene``.

    A route starts at one of its kind's anchor cells (drawn once per scene) away from the
    robot, visits three other anchors and comes back, along legs planned once per scene
    for the kind's footprint; a leg that meets a pallet (grown by the kind's clearance)
    is not used.

    Parameters
    ----------
    scene : Scene
        The static map.
    n : int
        Number of agents, >= 0.
    rng : numpy.random.Generator
        Every random choice comes from it.
    robot : (x, y, radius), optional
        The robot's start disc [m]; no agent starts within 1 m of it.
    pallets : tuple of (x, y, w, h)
        Axis-aligned pallets [m] the routes keep clear of.

    Raises
    ------
    ValueError
        ``n`` < 0, or no kind of agent fits anywhere on the map.
    """
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 0:
        raise ValueError(f"the number of agents must be an int >= 0, got {n!r}")
    if n == 0:
        return Agents.none()
    maps = {k.name: _kind_map(scene, k) for k in AGENT_KINDS}
    kinds = [k for k in AGENT_KINDS if len(maps[k.name].anchors) > 1]
    if not kinds:
        raise ValueError(f"no agent fits anywhere on {scene.name!r}: every aisle is too narrow")
    shares = np.array([k.share for k in kinds])
    blocked = {k.name: _pallet_mask(scene, maps[k.name], pallets) for k in kinds}
    rows, points, pauses, names = [], [], [], []
    offset = 0
    for _ in range(n):
        kind = kinds[int(rng.choice(len(kinds), p=shares / shares.sum()))]
        for _ in range(_ROUTE_TRIES):
            route = _route(maps[kind.name], blocked[kind.name], scene, rng, robot, kind)
            if route is not None:
                break
        else:
            continue
        pts, pause = route
        a = np.zeros(AK.N_AGENT)
        a[AK.A_X], a[AK.A_Y] = pts[0]
        a[AK.A_THETA] = math.atan2(pts[1, 1] - pts[0, 1], pts[1, 0] - pts[0, 0])
        a[AK.A_SHAPE] = kind.shape
        a[AK.A_HALF_LENGTH] = kind.half_length
        a[AK.A_HALF_WIDTH] = kind.half_width
        a[AK.A_SPEED] = rng.uniform(*kind.speeds)
        a[AK.A_SEG] = offset
        a[AK.A_WAIT] = rng.uniform(0.0, 2.0)
        a[AK.A_ROUTE_START] = offset
        a[AK.A_ROUTE_END] = offset + len(pts) - 1
        a[AK.A_DIR] = 1.0
        rows.append(a)
        points.append(pts)
        pauses.append(pause)
        names.append(kind.name)
        offset += len(pts)
    if not rows:
        return Agents.none()
    return Agents(np.ascontiguousarray(np.stack(rows)),
                  np.ascontiguousarray(np.concatenate(points)),
                  np.ascontiguousarray(np.concatenate(pauses)), tuple(names))


def _pallet_mask(scene: Scene, km: _KindMap,
                 pallets: tuple[tuple[float, float, float, float], ...]) -> NDArray[np.bool_]:
    """Flat mask of the cells the kind's centre must not visit because of the pallets
    (grown by its clearance)."""
    shape = km.costmap.shape
    mask = np.zeros(shape[0] * shape[1], bool)
    for p in pallets:
        cells = rect_cells(p, scene.resolution, scene.origin, shape, km.inscribed)
        mask[cells[:, 0] * shape[1] + cells[:, 1]] = True
    return mask


def _route(km: _KindMap, blocked: NDArray[np.bool_], scene: Scene, rng: np.random.Generator,
           robot: tuple[float, float, float] | None,
           kind: AgentKind) -> tuple[NDArray[np.float64], NDArray[np.float64]] | None:
    """A closed route: an anchor, three more, back; its points and pauses."""
    res, origin = scene.resolution, scene.origin
    n = len(km.anchors)
    w = km.costmap.shape[1]
    start = None
    for _ in range(_LEG_TRIES):
        i = int(rng.integers(n))
        cell = km.anchors[i]
        if blocked[cell[0] * w + cell[1]]:
            continue
        xy = planners.cell_to_world(cell, res, origin)
        if robot is None or math.hypot(xy[0] - robot[0], xy[1] - robot[1]) > (
            kind.bound + robot[2] + _KEEP_AWAY
        ):
            start = i
            break
    if start is None:
        return None
    here = start
    points: list[NDArray[np.float64]] = [planners.cell_to_world(km.anchors[start], res,
                                                                origin)[None]]
    ends: list[int] = []  # index of each destination in the route
    count = 1
    for d in range(_DESTINATIONS + 1):
        for _ in range(_LEG_TRIES):
            target = start if d == _DESTINATIONS else int(rng.integers(n))
            if target == here:
                continue
            leg = km.leg(here, target)
            if leg is None or blocked[leg[1]].any():
                if d == _DESTINATIONS:
                    return None
                continue
            points.append(leg[0])
            count += len(leg[0])
            ends.append(count - 1)
            here = target
            break
        else:
            return None
    route = np.concatenate(points)
    if len(route) < 3:
        return None
    pause = np.zeros(len(route))
    pause[ends[:-1]] = rng.uniform(*_PAUSE, size=len(ends) - 1)  # not at the start again
    return route, pause


def _centres(box: tuple[float, float, float, float], resolution: float,
             origin: tuple[float, float], shape: tuple[int, int]) -> tuple[NDArray, ...]:
    """Rows, columns and centres (x, y) [m] of the in-grid cells meeting ``box``
    ``(x0, y0, x1, y1)`` [m], as 2-D arrays (empty when it misses the grid)."""
    c0 = max(math.floor((box[0] - origin[0]) / resolution), 0)
    c1 = min(math.ceil((box[2] - origin[0]) / resolution), shape[1])
    r0 = max(math.floor((box[1] - origin[1]) / resolution), 0)
    r1 = min(math.ceil((box[3] - origin[1]) / resolution), shape[0])
    rr, cc = np.mgrid[r0 : max(r1, r0), c0 : max(c1, c0)]
    return (rr, cc, origin[0] + (cc + 0.5) * resolution, origin[1] + (rr + 0.5) * resolution)


def rect_cells(rect: tuple[float, float, float, float], resolution: float,
               origin: tuple[float, float], shape: tuple[int, int],
               pad: float = 0.0) -> NDArray[np.int64]:
    """(row, col) of the cells whose centres lie within ``pad`` [m] of the axis-aligned
    rectangle ``(x, y, w, h)`` [m] (inside it for ``pad=0``)."""
    x, y, w, h = rect
    rr, cc, px, py = _centres((x - pad, y - pad, x + w + pad, y + h + pad), resolution,
                              origin, shape)
    dx = np.maximum(np.maximum(x - px, px - (x + w)), 0.0)
    dy = np.maximum(np.maximum(y - py, py - (y + h)), 0.0)
    inside = np.hypot(dx, dy) <= pad if pad > 0 else (dx == 0) & (dy == 0)
    return np.stack([rr[inside], cc[inside]], axis=1).astype(np.int64)


def place_pallets(
    scene: Scene,
    n: int,
    rng: np.random.Generator,
    path: NDArray[np.float64],
    *,
    keep_clear: tuple[tuple[float, float], ...] = (),
    clearance: float = 1.0,
) -> tuple[tuple[float, float, float, float], ...]:
    """Up to ``n`` pallets ``(x, y, w, h)`` [m]: the even-numbered on ``path`` (a polyline
    [m]), the others anywhere in the aisles; none overlaps a static obstacle or comes
    within ``clearance`` [m] of a point of ``keep_clear`` (the robot's start and goal)."""
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 0:
        raise ValueError(f"the number of pallets must be an int >= 0, got {n!r}")
    occ = scene.occupancy
    res, origin = scene.resolution, scene.origin
    seg = np.hypot(*np.diff(path, axis=0).T)
    arc = np.concatenate([[0.0], np.cumsum(seg)])
    free = np.argwhere(scene.costmap.costs == 0)
    out: list[tuple[float, float, float, float]] = []
    for i in range(n):
        for _ in range(20):
            if i % 2 == 0 and arc[-1] > 4.0 * clearance:
                s = rng.uniform(0.25, 0.75) * arc[-1]
                j = min(int(np.searchsorted(arc, s, side="right")) - 1, len(seg) - 1)
                u = (s - arc[j]) / max(seg[j], 1e-12)
                cx, cy = path[j] + u * (path[j + 1] - path[j]) + rng.uniform(-0.3, 0.3, 2)
            else:
                cx, cy = planners.cell_to_world(free[int(rng.integers(len(free)))], res, origin)
            w, h = PALLET_SIZE if rng.random() < 0.5 else PALLET_SIZE[::-1]
            rect = (float(cx - w / 2), float(cy - h / 2), float(w), float(h))
            cells = rect_cells(rect, res, origin, occ.shape)
            if len(cells) == 0 or occ[cells[:, 0], cells[:, 1]].any():
                continue
            if any(_rect_distance(rect, p) < clearance for p in keep_clear):
                continue
            if any(_rects_overlap(rect, o) for o in out):
                continue
            out.append(rect)
            break
    return tuple(out)


def _rect_distance(rect: tuple[float, float, float, float], p: tuple[float, float]) -> float:
    x, y, w, h = rect
    dx = max(x - p[0], 0.0, p[0] - (x + w))
    dy = max(y - p[1], 0.0, p[1] - (y + h))
    return math.hypot(dx, dy)


def _rects_overlap(a: tuple[float, ...], b: tuple[float, ...]) -> bool:
    return a[0] < b[0] + b[2] and b[0] < a[0] + a[2] and a[1] < b[1] + b[3] and b[1] < a[1] + a[3]
