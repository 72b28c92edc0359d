"""Lifelong pick-and-deliver tasks: where they happen, the seeded stream, the assigner.

A task is: drive to a pick spot (a face of a rack or of an object area), dwell there, drive
to a drop spot (a pick station or a dock), dwell there. :func:`task_spots` finds the
spots of a scene, :class:`TaskStream` draws tasks from them with its own generator, and
:func:`assign` matches idle robots to open tasks from a cost matrix (MLB A* costs from
:func:`pick_costs`, which plans with :func:`planners.plan_many`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import cast

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import linear_sum_assignment

import planners
import warehouses

__all__ = ["ASSIGNERS", "Task", "TaskSpots", "TaskStream", "assign", "pick_costs", "task_spots"]

#: Assignment methods of :func:`assign`.
ASSIGNERS = ("greedy", "hungarian")

_FACE_GAP = 0.65  # [m] from a rack's face to a pick spot's centre
_FACE_STEP = 3.0  # [m] between pick spots along a face
_MIN_SPOTS = 4
_INLINE_PAIRS = 16
_SLOT = 0.8  # [m] between the drop slots of one station or dock
_SLOTS = ((0.0, 0.0), (-_SLOT, 0.0), (_SLOT, 0.0), (0.0, -_SLOT), (0.0, _SLOT))


@dataclass(frozen=True)
class Task:
    """One pick-and-deliver task.

    Attributes
    ----------
    id : int
        Its number in the stream (0, 1, ...).
    pick, drop : ndarray of float64, shape (2,)
        World (x, y) [m] of the pick and drop spots.
    pick_index, drop_index : int
        Indices into :attr:`TaskSpots.picks` / :attr:`TaskSpots.drops`.
    """

    id: int
    pick: NDArray[np.float64]
    drop: NDArray[np.float64]
    pick_index: int
    drop_index: int


@dataclass(frozen=True, eq=False)
class TaskSpots:
    """Where tasks pick and drop, world (x, y) [m]; each spot is a passable cell centre.

    Attributes
    ----------
    picks : ndarray of float64, shape (P, 2)
    drops : ndarray of float64, shape (D, 2)
    chargers : ndarray of float64, shape (C, 2)
    drop_groups : ndarray of int64, shape (D,), optional
        The station or dock each drop spot belongs to (its slots share a number); None:
        every drop spot is its own.
    """

    picks: NDArray[np.float64]
    drops: NDArray[np.float64]
    chargers: NDArray[np.float64]
    drop_groups: NDArray[np.int64] | None = None

    def __post_init__(self) -> None:
        groups = (np.arange(len(self.drops), dtype=np.int64) if self.drop_groups is None
                  else np.asarray(self.drop_groups, dtype=np.int64))
        if groups.shape != (len(self.drops),):
            raise ValueError(f"drop_groups must have one entry per drop spot "
                             f"({len(self.drops)}), got shape {groups.shape}")
        object.__setattr__(self, "drop_groups", groups)

    @property
    def groups(self) -> NDArray[np.int64]:
        """:attr:`drop_groups` as set after construction (never None there)."""
        return cast(NDArray[np.int64], self.drop_groups)

    def slots_of(self, drop_index: int) -> NDArray[np.intp]:
        """Indices of the drop spots of ``drop_index``'s station or dock (itself first)."""
        groups = self.groups
        same = np.flatnonzero(groups == groups[drop_index])
        return np.concatenate([[drop_index], same[same != drop_index]]).astype(np.intp)

    def map(self, fn: Callable[[NDArray[np.float64]], NDArray[np.float64]]) -> TaskSpots:
        """The spots moved by ``fn`` (one point to one point, e.g. a coordinator's snap),
        with duplicates removed (first kept), picks and drops kept apart."""
        def moved(pts: NDArray[np.float64], taken: set,
                  kept: list | None = None) -> NDArray[np.float64]:
            out = []
            for k, p in enumerate(pts):
                q = np.asarray(fn(np.asarray(p, dtype=np.float64)), dtype=np.float64)
                key = (round(float(q[0]), 6), round(float(q[1]), 6))
                if key not in taken:
                    taken.add(key)
                    out.append(q)
                    if kept is not None:
                        kept.append(k)
            return np.array(out, dtype=np.float64).reshape(-1, 2)

        taken: set = set()
        kept: list[int] = []
        drops = moved(self.drops, taken, kept)
        chargers = moved(self.chargers, taken)
        picks = moved(self.picks, taken)
        return TaskSpots(picks, drops, chargers, self.groups[np.array(kept, dtype=np.intp)])


def _passable(costmap: planners.Costmap, xy: NDArray[np.float64]) -> bool:
    r, c = costmap.world_to_cell(xy)
    h, w = costmap.costs.shape
    return bool(0 <= r < h and 0 <= c < w and costmap.costs[r, c] < planners.INSCRIBED)


def _nearest_passable(costmap: planners.Costmap, xy: NDArray[np.float64],
                      radius: float = 1.5) -> NDArray[np.float64] | None:
    """The centre of the passable cell nearest to ``xy`` within ``radius`` [m], or None."""
    res = costmap.resolution
    r0, c0 = costmap.world_to_cell(xy)
    k = math.ceil(radius / res)
    h, w = costmap.costs.shape
    rs = np.arange(max(r0 - k, 0), min(r0 + k + 1, h))
    cs = np.arange(max(c0 - k, 0), min(c0 + k + 1, w))
    if len(rs) == 0 or len(cs) == 0:
        return None
    sub = costmap.costs[np.ix_(rs, cs)] < planners.INSCRIBED
    if not sub.any():
        return None
    ii, jj = np.nonzero(sub)
    d = (rs[ii] - r0) ** 2 + (cs[jj] - c0) ** 2
    q = int(np.argmin(d))
    return np.asarray(costmap.cell_to_world((int(rs[ii[q]]), int(cs[jj[q]]))), dtype=np.float64)


def _cell_centre(costmap: planners.Costmap, xy: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.asarray(costmap.cell_to_world(costmap.world_to_cell(xy)), dtype=np.float64)


def task_spots(costmap: planners.Costmap, layout: warehouses.Layout | None = None,
               seed: int | np.random.Generator | None = 0, *, drop_slots: int = 1
               ) -> TaskSpots:
    """The pick, drop and charger spots of a map.

    Picks lie in front of the long faces of the layout's large shelves (racks) and object
    areas, every 3 m, 0.65 m off the face; drops are its pick stations and docks (with
    ``drop_slots`` > 1, also up to that many passable slots 0.8 m beside each, along x
    first); chargers its chargers. Every spot is moved to the nearest passable cell centre
    (within 1.5 m) or dropped. Without a layout (or with too few spots), picks and drops
    are drawn from the passable cells with ``seed``.

    Examples
    --------
    >>> import warehouses
    >>> lay = warehouses.generate("thesis")
    >>> cm = lay.to_costmap(resolution=0.1, inflation_cells=8, inscribed_radius=0.5)
    >>> spots = task_spots(cm, lay)
    >>> len(spots.picks) > 20, len(spots.drops)
    (True, 9)
    """
    picks: list[NDArray[np.float64]] = []
    drops: list[NDArray[np.float64]] = []
    chargers: list[NDArray[np.float64]] = []
    groups: list[int] = []  # the place of each drop spot

    def keep(out: list, xy: ArrayLike) -> None:
        p = np.asarray(xy, dtype=np.float64)
        q = _cell_centre(costmap, p) if _passable(costmap, p) else _nearest_passable(costmap, p)
        if q is not None and not any(np.allclose(q, o) for o in out):
            out.append(q)

    if layout is not None:
        for shelf in layout.shelves:
            if shelf.kind not in (warehouses.ShelfKind.LARGE_SHELF,
                                  warehouses.ShelfKind.OBJECT_AREA):
                continue
            long_x = shelf.w >= shelf.h
            length = shelf.w if long_x else shelf.h
            n = max(1, int(length // _FACE_STEP))
            for k in range(n):
                u = (k + 0.5) * length / n
                for side in (-1.0, 1.0):
                    if long_x:
                        y = shelf.y - _FACE_GAP if side < 0 else shelf.y + shelf.h + _FACE_GAP
                        keep(picks, (shelf.x + u, y))
                    else:
                        x = shelf.x - _FACE_GAP if side < 0 else shelf.x + shelf.w + _FACE_GAP
                        keep(picks, (x, shelf.y + u))
        for place in layout.places:
            if place.kind is warehouses.PlaceKind.CHARGER:
                keep(chargers, place.xy)
                continue
            # A station or dock takes several robots: its spot and slots beside it.
            got = 0
            for dx, dy in _SLOTS:
                if got == drop_slots:
                    break
                p = np.array([place.x + dx, place.y + dy])
                if dx == dy == 0.0 or _passable(costmap, p):
                    before = len(drops)
                    keep(drops, (float(p[0]), float(p[1])))
                    if len(drops) > before:
                        got += 1
                        groups.append(len(set(groups)) if got == 1 else groups[-1])
    rng = np.random.default_rng(seed)
    free = np.argwhere(costmap.costs == 0)
    if len(free) == 0:
        raise ValueError("the map has no free cell for task spots")
    for out in (picks, drops):
        while len(out) < _MIN_SPOTS:
            cell = free[int(rng.integers(len(free)))]
            keep(out, costmap.cell_to_world((int(cell[0]), int(cell[1]))))
    groups += list(range(len(set(groups)), len(set(groups)) + len(drops) - len(groups)))
    return TaskSpots(np.array(picks), np.array(drops), np.array(chargers).reshape(-1, 2),
                     np.array(groups, dtype=np.int64))


class TaskStream:
    """A seeded, endless stream of tasks on ``spots``: each draws a pick spot and a drop
    spot uniformly (with its own generator, so the stream depends only on the seed).

    Examples
    --------
    >>> import numpy as np
    >>> spots = TaskSpots(np.array([[1.0, 1.0], [2.0, 1.0]]), np.array([[5.0, 5.0]]),
    ...                   np.zeros((0, 2)))
    >>> s = TaskStream(spots, seed=3)
    >>> [t.id for t in (s.next(), s.next())], s.next().drop.tolist()
    ([0, 1], [5.0, 5.0])
    """

    def __init__(self, spots: TaskSpots, seed: int | np.random.Generator | None = None) -> None:
        if len(spots.picks) == 0 or len(spots.drops) == 0:
            raise ValueError("a task stream needs at least one pick and one drop spot")
        self.spots = spots
        self._rng = np.random.default_rng(seed)
        self._count = 0

    @property
    def issued(self) -> int:
        """Tasks drawn so far."""
        return self._count

    def next(self) -> Task:
        """The next task."""
        p = int(self._rng.integers(len(self.spots.picks)))
        d = int(self._rng.integers(len(self.spots.drops)))
        task = Task(self._count, self.spots.picks[p].copy(), self.spots.drops[d].copy(), p, d)
        self._count += 1
        return task


def assign(costs: NDArray[np.float64], method: str = "greedy") -> NDArray[np.int64]:
    """Match rows (idle robots) to columns (open tasks) by ``costs``; ``inf`` = impossible.

    ``"greedy"`` (nearest first): repeatedly the cheapest remaining (robot, task) pair,
    ties to the lower robot then task index. ``"hungarian"``: the least total cost over all
    matchings of min(rows, columns) pairs that avoid ``inf`` where possible
    (:func:`scipy.optimize.linear_sum_assignment`). Returns each row's column, -1 for none.

    Examples
    --------
    >>> import numpy as np
    >>> c = np.array([[1.0, 2.0], [1.5, 10.0]])
    >>> assign(c).tolist(), assign(c, "hungarian").tolist()
    ([0, 1], [1, 0])
    """
    if method not in ASSIGNERS:
        raise ValueError(f"unknown assignment method {method!r}; choose one of {ASSIGNERS}")
    c = np.asarray(costs, dtype=np.float64)
    if c.ndim != 2:
        raise ValueError(f"costs must be a 2-D matrix (robots x tasks), got shape {c.shape}")
    if np.isnan(c).any():
        raise ValueError("costs must not contain NaN")
    out = np.full(c.shape[0], -1, dtype=np.int64)
    if c.size == 0:
        return out
    if method == "greedy":
        order = np.lexsort((np.tile(np.arange(c.shape[1]), c.shape[0]),
                            np.repeat(np.arange(c.shape[0]), c.shape[1]), c.ravel()))
        used_r = np.zeros(c.shape[0], bool)
        used_c = np.zeros(c.shape[1], bool)
        for flat in order:
            r, k = divmod(int(flat), c.shape[1])
            if not math.isfinite(c[r, k]):
                break
            if used_r[r] or used_c[k]:
                continue
            out[r] = k
            used_r[r] = used_c[k] = True
        return out
    finite = np.isfinite(c)
    if not finite.any():
        return out
    big = (np.abs(c[finite]).max() + 1.0) * (c.size + 1)
    rows, cols = linear_sum_assignment(np.where(finite, c, big))
    for r, k in zip(rows, cols, strict=False):
        if finite[r, k]:
            out[r] = k
    return out


def pick_costs(costmap: planners.Costmap, robots: NDArray[np.float64],
               picks: NDArray[np.float64], candidates: int | None = 8
               ) -> tuple[NDArray[np.float64], dict[tuple[int, int], planners.PlanResult]]:
    """MLB A* costs from each robot (R, 2) to each pick (T, 2), world [m], planned with
    :func:`planners.plan_many`; only each robot's ``candidates`` nearest picks (straight
    line) are planned, the rest are ``inf`` (``None``: all). Returns the (R, T) costs and the
    plans by (robot, task) index."""
    robots = np.asarray(robots, dtype=np.float64).reshape(-1, 2)
    picks = np.asarray(picks, dtype=np.float64).reshape(-1, 2)
    costs = np.full((len(robots), len(picks)), np.inf)
    if len(robots) == 0 or len(picks) == 0:
        return costs, {}
    d = np.hypot(robots[:, None, 0] - picks[None, :, 0], robots[:, None, 1] - picks[None, :, 1])
    k = len(picks) if candidates is None else min(int(candidates), len(picks))
    near = np.argsort(d, axis=1, kind="stable")[:, :k]
    pairs = [(r, int(t)) for r in range(len(robots)) for t in near[r]]
    # Inline for a few pairs (one robot turning idle): starting threads costs more.
    results = planners.plan_many(costmap, np.array([robots[r] for r, _ in pairs]),
                                 np.array([picks[t] for _, t in pairs]), frame="world",
                                 threads=None if len(pairs) > _INLINE_PAIRS else 1)
    plans = {}
    for (r, t), res in zip(pairs, results, strict=False):
        if isinstance(res, planners.PlanResult):
            costs[r, t] = res.cost
            plans[(r, t)] = res
    return costs, plans
