"""Random start and goal points in a costmap's free space, fast enough for every reset.

The expensive part (labelling the connected regions, grouping the free cells by region)
is computed once per costmap object and cached in a ``weakref.WeakKeyDictionary``; a
costmap's cost array is read-only, so the cache never goes stale. A sample then costs a
few random draws.
"""

from __future__ import annotations

import math
import threading
import weakref
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage

import planners
from planners.validation import number

__all__ = ["free_regions", "sample_start_goal"]

_GOAL_BATCH = 64  # goal candidates drawn at once
_GOAL_BATCHES = 8  # batches (2 small, then 8x larger) before scanning the whole region
_START_TRIES = 64  # starts tried before falling back to a region's farthest pair


@dataclass
class _FreeSpace:
    """Free (cost 0) cells of one costmap grouped by passable region (private)."""

    labels: NDArray[np.int32]  # (H, W) region of every passable (< 253) cell, 0 elsewhere
    order: NDArray[np.int64]  # flat indices of cost-0 cells, grouped by region
    start: NDArray[np.int64]  # order[start[k]:start[k + 1]] are the cost-0 cells of region k
    counts: NDArray[np.int64]  # number of cost-0 cells of each region (region 0: none)
    diag: NDArray[np.float64]  # bounding-box diagonal [m] of each region's cost-0 cells
    width: int
    resolution: float
    origin: tuple[float, float]
    hulls: dict[int, NDArray[np.int64]] = field(default_factory=dict)  # built lazily

    @property
    def n_free(self) -> int:
        return int(self.order.size)


_CACHE: weakref.WeakKeyDictionary[planners.Costmap, dict[float, _FreeSpace]] = (
    weakref.WeakKeyDictionary()
)
_LOCK = threading.Lock()


def disc_fits(blocked: NDArray[np.bool_], radius_cells: float) -> NDArray[np.bool_]:
    """True on the cells whose centre is farther than ``radius_cells`` from every blocked
    cell's square and from the grid's edge (outside the grid counts as blocked; touching
    counts as overlapping, so a float rounding in the world's test cannot flip a tie).

    Exact for squares: the disc at cell ``(i, j)`` overlaps the square of cell ``(k, l)``
    when ``(|i-k| - 1/2)_+^2 + (|j-l| - 1/2)_+^2 < radius_cells^2``. The footprint is
    applied row offset by row offset, each a 1-D dilation through a cumulative sum, so the
    cost is O(cells x footprint rows).
    """
    blocked = np.asarray(blocked, dtype=bool)
    h, w = blocked.shape
    big = radius_cells * (1.0 + 1e-9) + 1e-9  # a hair conservative, for float ties
    if radius_cells <= 0:
        return ~blocked
    pad = math.ceil(big + 0.5) + 1
    padded = np.ones((h + 2 * pad, w + 2 * pad), dtype=bool)
    padded[pad:pad + h, pad:pad + w] = blocked
    csum = np.zeros((padded.shape[0], padded.shape[1] + 1), dtype=np.int32)
    np.cumsum(padded, axis=1, out=csum[:, 1:])
    unsafe = np.zeros((h, w), dtype=bool)
    for di in range(-pad, pad + 1):
        ay = max(abs(di) - 0.5, 0.0)
        if ay >= big:
            continue
        half = math.ceil(math.sqrt(big * big - ay * ay) + 0.5) - 1  # |dj| <= half
        rows = csum[pad + di:pad + di + h]
        # any blocked cell in columns [j - half, j + half] of the padded row
        hits = rows[:, pad + half + 1:pad + half + 1 + w] - rows[:, pad - half:pad - half + w]
        unsafe |= hits > 0
    return ~unsafe


def _build(cm: planners.Costmap, clearance: float) -> _FreeSpace:
    costs = cm.costs
    # Passable cells under the planners' default cost model (< 253, no corner cutting):
    # their 4-connected regions are exactly the regions the planners can move within.
    labels, n = ndimage.label(costs < planners.INSCRIBED)
    labels = labels.astype(np.int32, copy=False)
    labels.flags.writeable = False
    ok = costs == planners.FREE
    # The robot's disc must fit: off lethal and unknown cells and inside the grid.
    ok &= disc_fits(costs >= planners.LETHAL, clearance / cm.resolution)
    flat_free = np.flatnonzero(ok.ravel())
    region = labels.ravel()[flat_free]  # >= 1: cost-0 cells are passable
    idx = np.argsort(region, kind="stable")
    order = flat_free[idx]
    counts = np.bincount(region, minlength=n + 1)
    start = np.zeros(n + 2, dtype=np.int64)
    np.cumsum(counts, out=start[1:])
    w = costs.shape[1]
    rows, cols = np.divmod(flat_free, w)
    diag = np.zeros(n + 1, dtype=np.float64)
    if flat_free.size:
        big = np.iinfo(np.int64).max
        rmin = np.full(n + 1, big)
        cmin = np.full(n + 1, big)
        rmax = np.full(n + 1, -1)
        cmax = np.full(n + 1, -1)
        np.minimum.at(rmin, region, rows)
        np.minimum.at(cmin, region, cols)
        np.maximum.at(rmax, region, rows)
        np.maximum.at(cmax, region, cols)
        has = counts > 0
        diag[has] = np.hypot(rmax[has] - rmin[has], cmax[has] - cmin[has]) * cm.resolution
    return _FreeSpace(
        labels, order, start, counts.astype(np.int64), diag, w, cm.resolution, cm.origin
    )


def _free_space(cm: planners.Costmap, clearance: float = 0.0) -> _FreeSpace:
    fs = _CACHE.get(cm, {}).get(clearance)
    if fs is None:
        with _LOCK:
            per = _CACHE.setdefault(cm, {})
            fs = per.get(clearance)
            if fs is None:
                fs = _build(cm, clearance)
                per[clearance] = fs
    return fs


def free_regions(costmap: planners.Costmap) -> tuple[NDArray[np.int32], NDArray[np.int64]]:
    """The connected regions a planner can move in, and the free cells in each.

    Parameters
    ----------
    costmap : planners.Costmap

    Returns
    -------
    labels : ndarray of int32, shape (rows, cols)
        Region number (1, 2, ...) of every passable cell (cost < 253, 4-connected, which is
        what 8-connected moves without corner cutting can reach), 0 on impassable cells.
    n_free : ndarray of int64
        ``n_free[k]`` is the number of free (cost 0) cells in region ``k``; ``n_free[0]``
        is 0.

    Examples
    --------
    >>> import numpy as np, planners
    >>> occ = np.zeros((9, 30), bool); occ[:, 15] = True
    >>> labels, n_free = free_regions(planners.Costmap.from_occupancy(occ))
    >>> int(labels.max()), n_free.tolist()
    (2, [0, 90, 81])
    """
    if not isinstance(costmap, planners.Costmap):
        raise TypeError(f"costmap must be a planners.Costmap, got {type(costmap).__name__}")
    fs = _free_space(costmap)
    return fs.labels, fs.counts.copy()


def _hull(fs: _FreeSpace, k: int) -> NDArray[np.int64]:
    """Flat indices of cost-0 cells of region ``k`` that include its convex hull's corners.

    The farthest cell of the region from any point is one of them. Candidates are the
    first and last cell of every row (cells are grouped by region in flat order).
    """
    hit = fs.hulls.get(k)
    if hit is not None:
        return hit
    cells = fs.order[fs.start[k] : fs.start[k + 1]]
    rows = cells // fs.width
    _, first = np.unique(rows, return_index=True)
    last = np.r_[first[1:] - 1, len(cells) - 1]
    cand = np.unique(np.r_[cells[first], cells[last]])
    if len(cand) > 3:
        from scipy.spatial import ConvexHull, QhullError

        rc = np.stack(np.divmod(cand, fs.width), axis=1).astype(np.float64)
        try:
            cand = cand[ConvexHull(rc).vertices]
        except QhullError:  # all on one line: keep every candidate
            pass
    fs.hulls[k] = cand
    return cand


def _diameter(fs: _FreeSpace, k: int) -> tuple[float, int, int]:
    """Farthest pair of cost-0 cells of region ``k``: (distance [m], flat a, flat b)."""
    hull = _hull(fs, k)
    r, c = np.divmod(hull, fs.width)
    d2 = (r[:, None] - r[None, :]) ** 2 + (c[:, None] - c[None, :]) ** 2
    i, j = np.unravel_index(int(d2.argmax()), d2.shape)
    return math.sqrt(float(d2[i, j])) * fs.resolution, int(hull[i]), int(hull[j])


def sample_start_goal(
    costmap: planners.Costmap, rng: np.random.Generator, min_distance: float,
    *, clearance: float = 0.0,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Draw a random start and goal in the free space of a costmap.

    Both are centres of free cells (cost 0, so never in the inflated band), in the same
    connected region of passable cells (cost < 253), at least ``min_distance`` apart,
    where a disc of radius ``clearance`` fits: inside the grid and off every lethal or
    unknown (cost >= 254) cell's square.
    The start is uniform over the free cells from which such a goal exists, and the goal
    uniform over the free cells of its region far enough from the start.

    Parameters
    ----------
    costmap : planners.Costmap
        The map; its regions are computed on the first call and cached per costmap object.
    rng : numpy.random.Generator
        The caller's generator (the env passes ``self.np_random``).
    min_distance : float
        Smallest straight-line distance [m] between start and goal, >= 0.
    clearance : float
        Radius [m] of the robot's disc, >= 0: it must fit at the start and the goal
        (a free cell by a map's edge or beside unknown space is refused).

    Returns
    -------
    start, goal : ndarray of float64, shape (2,)
        World points ``(x, y)`` [m].

    Raises
    ------
    ValueError
        No free cell (where the disc fits), or no two of one region ``min_distance``
        apart.

    Examples
    --------
    >>> import numpy as np, warehouses
    >>> cm = warehouses.generate("thesis").to_costmap()
    >>> s, g = sample_start_goal(cm, np.random.default_rng(0), min_distance=10.0)
    >>> bool(np.hypot(*(g - s)) >= 10.0), int(cm.costs[tuple(cm.world_to_cell(s))])
    (True, 0)
    """
    if not isinstance(costmap, planners.Costmap):
        raise TypeError(f"costmap must be a planners.Costmap, got {type(costmap).__name__}")
    if not isinstance(rng, np.random.Generator):
        raise TypeError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}")
    dmin = number("min_distance", min_distance, low=0, kind="a number of metres", unit=" m")
    number("clearance", clearance, low=0, kind="a number of metres", unit=" m")
    fs = _free_space(costmap, float(clearance))
    if fs.n_free == 0:
        raise ValueError(
            "the costmap has no free (cost 0) cell to start or end at"
            + (f" where a {float(clearance):g} m disc fits" if clearance else "")
        )
    ok = fs.diag >= dmin
    if not ok.any():
        raise ValueError(
            f"no two free cells of one connected region are {dmin} m apart "
            f"(the widest region spans {fs.diag.max():.2f} m)"
        )
    a, b = _sample(fs, rng, dmin, ok)
    return _to_world(fs, a), _to_world(fs, b)


def _to_world(fs: _FreeSpace, flat: int) -> NDArray[np.float64]:
    r, c = divmod(int(flat), fs.width)
    return planners.cell_to_world((r, c), fs.resolution, fs.origin)


def _pick_start(fs: _FreeSpace, rng: np.random.Generator, ok: NDArray[np.bool_]) -> tuple[int, int]:
    """A uniform free cell among the regions flagged ``ok``: (flat index, region)."""
    if np.all(ok | (fs.counts == 0)):
        i = int(rng.integers(fs.n_free))
    else:
        sizes = np.where(ok, fs.counts, 0)
        cum = np.cumsum(sizes)
        u = int(rng.integers(int(cum[-1])))
        k = int(np.searchsorted(cum, u, side="right"))
        i = int(fs.start[k]) + u - int(cum[k - 1] if k else 0)
    k = int(np.searchsorted(fs.start, i, side="right")) - 1
    return int(fs.order[i]), k


def _sample(
    fs: _FreeSpace, rng: np.random.Generator, dmin: float, ok: NDArray[np.bool_]
) -> tuple[int, int]:
    ok = ok.copy()
    ok[0] = False
    w, res = fs.width, fs.resolution
    dmin2 = (dmin / res) ** 2  # [cells^2]
    for _ in range(_START_TRIES):
        s, k = _pick_start(fs, rng, ok)
        lo, hi = int(fs.start[k]), int(fs.start[k + 1])
        sr, sc = divmod(s, w)
        hull_checked = False
        for batch in range(_GOAL_BATCHES):
            if batch == 2:
                hr, hc = np.divmod(_hull(fs, k), w)
                if ((hr - sr) ** 2 + (hc - sc) ** 2).max() < dmin2:
                    break  # nothing in the region is far enough from this start
                hull_checked = True
            size = _GOAL_BATCH if batch < 2 else 8 * _GOAL_BATCH
            cand = fs.order[rng.integers(lo, hi, size=size)]
            cr, cc = np.divmod(cand, w)
            far = np.flatnonzero((cr - sr) ** 2 + (cc - sc) ** 2 >= dmin2)
            if far.size:
                return s, int(cand[far[0]])
        if not hull_checked:
            continue  # draw another start
        cells = fs.order[lo:hi]
        cr, cc = np.divmod(cells, w)
        far = np.flatnonzero((cr - sr) ** 2 + (cc - sc) ** 2 >= dmin2)
        return s, int(cells[far[int(rng.integers(far.size))]])
    # Starts keep landing where nothing is far enough (a region barely min_distance
    # across): use a region's farthest pair.
    best = [(k, _diameter(fs, k)) for k in np.flatnonzero(ok)]
    best = [(k, d) for k, d in best if d[0] >= dmin - 1e-9]
    if not best:
        raise ValueError(f"no two free cells of one connected region are {dmin} m apart")
    _, (_, a, b) = best[int(rng.integers(len(best)))]
    return (a, b) if rng.random() < 0.5 else (b, a)
