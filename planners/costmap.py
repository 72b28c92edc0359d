"""The costmap: uint8 cell costs in Nav2's convention, with the thesis's and Nav2's inflation.

Cost values: 0 free, 1..252 graded (near obstacles), 253 inscribed, 254 lethal, 255 unknown.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import ndimage

from ._kernels.inflation import bounded_sq_distance
from .coords import cell_to_world, world_to_cell
from .errors import CostmapError

__all__ = [
    "FREE",
    "INSCRIBED",
    "LETHAL",
    "UNKNOWN",
    "Costmap",
    "Nav2Inflation",
    "ThesisInflation",
    "cost_name",
]

FREE = 0
INSCRIBED = 253
LETHAL = 254
UNKNOWN = 255


def cost_name(cost: int) -> str:
    """What a cost value means in Nav2's convention.

    Examples
    --------
    >>> [cost_name(c) for c in (0, 90, 253, 254, 255)]
    ['free', 'graded', 'inscribed', 'lethal', 'unknown']
    """
    if cost == FREE:
        return "free"
    return {INSCRIBED: "inscribed", LETHAL: "lethal", UNKNOWN: "unknown"}.get(cost, "graded")


@dataclass(frozen=True)
class ThesisInflation:
    """The thesis's inflation: ``253 * exp(-d / (radius / 3))`` for free cells with ``d <= radius``.

    Parameters
    ----------
    radius : int
        Inflation radius [cells], 0..(any); the thesis's GUI slider runs 0..20, default 5.
        ``d`` is the Euclidean distance [cells] from a free cell's centre to the nearest
        obstacle cell's centre. Costs are truncated to integers and clipped to [1, 253].
    inscribed_radius : float
        Cells with ``d * resolution <= inscribed_radius`` [m] get 253 (inscribed, impassable).
        0 (the thesis) marks none. The environment sets it to the robot's radius.
    """

    radius: int = 5
    inscribed_radius: float = 0.0

    def __post_init__(self) -> None:
        if not isinstance(self.radius, (int, np.integer)) or isinstance(self.radius, bool):
            raise CostmapError(
                f"inflation radius must be an int number of cells, got {self.radius!r}"
            )
        if self.radius < 0:
            raise CostmapError(f"inflation radius must be >= 0 cells, got {self.radius}")
        if not np.isfinite(self.inscribed_radius) or self.inscribed_radius < 0:
            raise CostmapError(
                f"inscribed_radius must be finite and >= 0 m, got {self.inscribed_radius!r}"
            )


@dataclass(frozen=True)
class Nav2Inflation:
    """Nav2's inflation layer: 253 within ``inscribed_radius``, then
    ``252 * exp(-cost_scaling_factor * (d - inscribed_radius))`` out to ``inflation_radius``.

    Parameters
    ----------
    inscribed_radius : float
        Robot's inscribed radius [m].
    inflation_radius : float
        Distance [m] from obstacles beyond which cells are free (0).
    cost_scaling_factor : float
        Exponential decay rate [1/m].
    """

    inscribed_radius: float = 0.3
    inflation_radius: float = 0.55
    cost_scaling_factor: float = 10.0

    def __post_init__(self) -> None:
        for name in ("inscribed_radius", "inflation_radius", "cost_scaling_factor"):
            v = getattr(self, name)
            if not np.isfinite(v) or v < 0:
                raise CostmapError(f"{name} must be finite and >= 0, got {v!r}")


Inflation = ThesisInflation | Nav2Inflation
#: The thesis GUI's default: radius 5 cells.
DEFAULT_INFLATION = ThesisInflation()


def _validate_grid(name: str, grid: ArrayLike) -> NDArray[np.bool_]:
    a = np.asarray(grid)
    if a.ndim != 2 or a.shape[0] < 1 or a.shape[1] < 1:
        raise CostmapError(f"{name} must be a non-empty 2-D array, got shape {a.shape}")
    if a.dtype != np.bool_:
        if not np.issubdtype(a.dtype, np.integer):
            raise CostmapError(f"{name} must be bool (True = occupied), got dtype {a.dtype}")
        if a.size and (a.min() < 0 or a.max() > 1):
            raise CostmapError(f"{name} of dtype {a.dtype} must hold only 0 and 1")
        a = a.astype(bool)
    return a


#: Beyond this reach [cells] stamping discs costs more than scipy's full distance transform.
_STAMP_REACH = 16.0


def _near_obstacles(
    occupancy: NDArray[np.bool_], reach: float
) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
    """Flat indices of the free cells within ``reach`` [cells] of an obstacle, and their
    Euclidean distance [cells] to the nearest obstacle cell (centre to centre)."""
    if reach <= _STAMP_REACH:
        r2_max = math.floor(reach * reach) + 2  # a margin over float rounding; exact inside
        d2 = bounded_sq_distance(np.ascontiguousarray(occupancy), r2_max, 2**40).ravel()
        near = np.flatnonzero((d2 > 0) & (d2 <= r2_max))
        d = np.sqrt(d2[near].astype(np.float64))
    else:
        full = ndimage.distance_transform_edt(~occupancy).ravel()
        near = np.flatnonzero((full > 0) & (full <= reach + 1.0))
        d = full[near]
    return near, d


def inflate(
    occupancy: NDArray[np.bool_], inflation: Inflation, resolution: float
) -> NDArray[np.uint8]:
    """Cost grid (uint8) of an occupancy grid under ``inflation``; obstacles get 254.

    Distances are Euclidean, in cells, from a free cell's centre to the nearest obstacle
    cell's centre (what scipy's ``distance_transform_edt`` gives), computed only where they
    can matter.
    """
    costs = np.zeros(occupancy.shape, dtype=np.uint8)
    if not occupancy.any():
        return costs
    inscribed = inflation.inscribed_radius / resolution  # [cells]
    if isinstance(inflation, ThesisInflation):
        reach = max(float(inflation.radius), inscribed)
    else:
        reach = max(inflation.inflation_radius / resolution, inscribed)
    near, d = _near_obstacles(occupancy, reach)
    flat = costs.ravel()
    if isinstance(inflation, ThesisInflation):
        r = inflation.radius
        if r > 0:
            band = d <= r
            val = 253.0 * np.exp(-d[band] / (r / 3.0))
            flat[near[band]] = np.clip(val, 1.0, 253.0).astype(np.uint8)
    else:
        band = d * resolution <= inflation.inflation_radius
        val = 252.0 * np.exp(
            -inflation.cost_scaling_factor * (d[band] * resolution - inflation.inscribed_radius)
        )
        flat[near[band]] = np.clip(val, 0.0, 252.0).astype(np.uint8)
    if inflation.inscribed_radius > 0:
        flat[near[d * resolution <= inflation.inscribed_radius]] = INSCRIBED
    costs[occupancy] = LETHAL
    return costs


@dataclass(frozen=True, eq=False)
class Costmap:
    """A 2-D grid of uint8 costs (Nav2's convention) with its place in the world.

    Cells of cost >= 253 are impassable; 255 (unknown) is impassable unless a cost model
    allows unknown space. Row index grows with y and column index with x (see
    :mod:`planners.coords`). The cost array is stored read-only, so planners may cache what
    they derive from it (neighbour masks, landmark tables) per costmap object.

    Parameters
    ----------
    costs : ndarray of uint8, shape (H, W)
        Cell costs.
    resolution : float
        Cell size [m/cell], default 0.05 (the thesis's maps).
    origin : tuple of float
        World position (x, y) [m] of the lower-left corner of cell (0, 0).

    Examples
    --------
    >>> import numpy as np
    >>> occ = np.zeros((20, 30), dtype=bool); occ[10, 5:25] = True
    >>> cm = Costmap.from_occupancy(occ, inflation=ThesisInflation(radius=3))
    >>> cm.shape, int(cm.costs[10, 10]), int(cm.costs[11, 10])
    ((20, 30), 254, 93)
    """

    costs: NDArray[np.uint8]
    resolution: float = 0.05
    origin: tuple[float, float] = (0.0, 0.0)
    _fingerprint: list = field(default_factory=list, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        c = self.costs
        if not isinstance(c, np.ndarray):
            raise CostmapError(f"costs must be a numpy array of uint8, got {type(c).__name__}")
        if c.dtype != np.uint8:
            raise CostmapError(f"costs must have dtype uint8, got {c.dtype}")
        if c.ndim != 2 or c.shape[0] < 1 or c.shape[1] < 1:
            raise CostmapError(f"costs must be a non-empty 2-D array, got shape {c.shape}")
        if c.size >= 2**31 - 1:
            raise CostmapError(f"costmap of {c.size} cells is too large (max 2**31 - 2)")
        res = float(self.resolution)
        if not np.isfinite(res) or res <= 0:
            raise CostmapError(
                f"resolution must be a finite number > 0 m/cell, got {self.resolution!r}"
            )
        try:
            ox, oy = (float(v) for v in self.origin)
        except (TypeError, ValueError):
            raise CostmapError(f"origin must be (x, y) in metres, got {self.origin!r}") from None
        if not (np.isfinite(ox) and np.isfinite(oy)):
            raise CostmapError(f"origin must be finite, got {self.origin!r}")
        frozen = np.array(c, dtype=np.uint8, order="C", copy=True)
        frozen.flags.writeable = False
        object.__setattr__(self, "costs", frozen)
        object.__setattr__(self, "resolution", res)
        object.__setattr__(self, "origin", (ox, oy))

    def __reduce__(self) -> tuple:
        # Rebuild through __init__ so an unpickled costmap is read-only again.
        return (type(self), (np.array(self.costs), self.resolution, self.origin))

    @classmethod
    def from_occupancy(
        cls,
        occupancy: ArrayLike,
        *,
        resolution: float = 0.05,
        origin: tuple[float, float] = (0.0, 0.0),
        inflation: Inflation | None = DEFAULT_INFLATION,
        unknown: ArrayLike | None = None,
    ) -> Costmap:
        """Build a costmap from an occupancy grid (True = occupied).

        Parameters
        ----------
        occupancy : array_like of bool, shape (H, W)
            True where a cell is occupied (lethal, 254).
        resolution, origin
            As for :class:`Costmap`.
        inflation : ThesisInflation or Nav2Inflation or None
            How free cells near obstacles are graded. Default ``ThesisInflation(radius=5)``;
            None for no band (obstacles 254, every other cell 0).
        unknown : array_like of bool, optional
            True where a cell is unknown (255); unknown cells do not inflate.

        Returns
        -------
        Costmap
        """
        occ = _validate_grid("occupancy", occupancy)
        if inflation is None:
            inflation = ThesisInflation(radius=0)
        if not isinstance(inflation, (ThesisInflation, Nav2Inflation)):
            raise CostmapError(
                "inflation must be ThesisInflation or Nav2Inflation, "
                f"got {type(inflation).__name__}"
            )
        if isinstance(resolution, bool) or not isinstance(
            resolution, (int, float, np.integer, np.floating)
        ) or not np.isfinite(float(resolution)) or float(resolution) <= 0:
            raise CostmapError(  # checked before inflating, which divides by it
                f"resolution must be a finite number > 0 m/cell, got {resolution!r}"
            )
        costs = inflate(occ, inflation, float(resolution))
        if unknown is not None:
            unk = _validate_grid("unknown", unknown)
            if unk.shape != occ.shape:
                raise CostmapError(
                    f"unknown mask shape {unk.shape} differs from occupancy shape {occ.shape}"
                )
            costs[unk & ~occ] = UNKNOWN
        return cls(costs, resolution=resolution, origin=origin)

    @classmethod
    def from_image(
        cls,
        image: ArrayLike,
        *,
        resolution: float = 0.05,
        origin: tuple[float, float] = (0.0, 0.0),
        inflation: Inflation | None = DEFAULT_INFLATION,
    ) -> Costmap:
        """Build a costmap from a grey image as the thesis's GUI did: a pixel < 128 is an obstacle.

        The image's first row is the top of the map (largest y); it is flipped so that
        row index grows with y.
        """
        img = np.asarray(image)
        if img.ndim == 3:
            img = img[..., :3].mean(axis=2)
        if img.ndim != 2:
            raise CostmapError(
                f"image must be 2-D grey or (H, W, 3|4) colour, got shape {img.shape}"
            )
        return cls.from_occupancy(
            np.flipud(img < 128), resolution=resolution, origin=origin, inflation=inflation
        )

    @property
    def shape(self) -> tuple[int, int]:
        """(rows, cols) of the grid."""
        return self.costs.shape  # type: ignore[return-value]

    @property
    def size_m(self) -> tuple[float, float]:
        """World extent (width along x, height along y) [m]."""
        h, w = self.shape
        return (w * self.resolution, h * self.resolution)

    def world_to_cell(self, xy: ArrayLike) -> NDArray[np.int64]:
        """World ``(x, y)`` [m] to ``(row, col)``; see :func:`planners.world_to_cell`."""
        return world_to_cell(xy, self.resolution, self.origin)

    def cell_to_world(self, rc: ArrayLike) -> NDArray[np.float64]:
        """``(row, col)`` to the world ``(x, y)`` [m] of the cell centre."""
        return cell_to_world(rc, self.resolution, self.origin)

    def in_bounds(self, rc: ArrayLike) -> bool:
        """True when the cell ``(row, col)`` lies inside the grid."""
        r, c = (int(v) for v in np.asarray(rc).reshape(2))
        h, w = self.shape
        return 0 <= r < h and 0 <= c < w

    def fingerprint(self) -> str:
        """A hash of the costs and the grid shape; landmark files carry it."""
        if not self._fingerprint:
            import hashlib

            h = hashlib.blake2b(digest_size=16)
            h.update(np.asarray(self.shape, dtype=np.int64).tobytes())
            h.update(self.costs.tobytes())
            self._fingerprint.append(h.hexdigest())
        return self._fingerprint[0]
