"""Grid cells and world coordinates: the one pair of conversion functions.

Cells are ``(row, col)`` integers. The world is ``(x, y)`` in metres. Column index grows
with x and row index grows with y; ``origin`` is the world position of the outer corner of
cell ``(0, 0)`` (the lower-left corner, as in a ROS map's ``origin``).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["cell_to_world", "world_to_cell"]


def world_to_cell(
    xy: ArrayLike, resolution: float, origin: tuple[float, float] = (0.0, 0.0)
) -> NDArray[np.int64]:
    """Convert world points ``(x, y)`` [m] to the cells ``(row, col)`` that contain them.

    Parameters
    ----------
    xy : array_like, shape (2,) or (N, 2)
        Points in metres.
    resolution : float
        Cell size [m/cell].
    origin : tuple of float
        World position [m] of the lower-left corner of cell (0, 0).

    Returns
    -------
    ndarray of int64, shape (2,) or (N, 2)
        ``(row, col)`` per point. No bounds check: the caller decides what outside means.

    Examples
    --------
    >>> world_to_cell((0.12, 0.07), 0.05).tolist()
    [1, 2]
    """
    p = np.asarray(xy, dtype=np.float64)
    if p.shape[-1] != 2:
        raise ValueError(f"world points must have shape (2,) or (N, 2), got {p.shape}")
    col = np.floor((p[..., 0] - origin[0]) / resolution)
    row = np.floor((p[..., 1] - origin[1]) / resolution)
    return np.stack([row, col], axis=-1).astype(np.int64)


def cell_to_world(
    rc: ArrayLike, resolution: float, origin: tuple[float, float] = (0.0, 0.0)
) -> NDArray[np.float64]:
    """Convert cells ``(row, col)`` to the world position ``(x, y)`` [m] of their centres.

    Examples
    --------
    >>> cell_to_world((1, 2), 0.05).round(3).tolist()
    [0.125, 0.075]
    """
    c = np.asarray(rc, dtype=np.float64)
    if c.shape[-1] != 2:
        raise ValueError(f"cells must have shape (2,) or (N, 2), got {c.shape}")
    x = origin[0] + (c[..., 1] + 0.5) * resolution
    y = origin[1] + (c[..., 0] + 0.5) * resolution
    return np.stack([x, y], axis=-1)
