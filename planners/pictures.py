"""Pictures of costmaps and planner paths as numpy RGB arrays (no pygame, no matplotlib).

Images put north up: image row 0 is the costmap's last row (largest y). One palette
(:data:`PALETTE`) colours costmaps everywhere (warehouse previews, env frames, planner
figures). Colours of the planners are the thesis's: MLB A* red, A* green, Dijkstra blue,
bidirectional A* magenta.
"""

from __future__ import annotations

import itertools
import os
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .costmap import INSCRIBED, LETHAL, UNKNOWN, Costmap
from .files import write_atomic
from .registry import planner_names, planner_spec
from .result import PlanResult

__all__ = [
    "PALETTE",
    "PLANNER_COLOURS",
    "VARIANT_COLOURS",
    "CostmapPalette",
    "costmap_rgb",
    "draw_marker",
    "draw_polyline",
    "plan_picture",
    "save_png",
    "tint",
]

Colour = tuple[int, int, int]

#: Colours of the rows that run a planner with options rather than a planner of its own.
VARIANT_COLOURS: dict[str, Colour] = {"mlb_astar[thesis]": (245, 140, 0)}


class _Colours(Mapping[str, Colour]):
    """Key -> colour: each registered planner's ``PlannerSpec.colour``, and the variants'."""

    def __getitem__(self, key: str) -> Colour:
        if key in VARIANT_COLOURS:
            return VARIANT_COLOURS[key]
        try:
            return planner_spec(key).colour
        except ValueError:
            raise KeyError(key) from None

    def __iter__(self) -> Iterator[str]:
        return iter((*planner_names(), *VARIANT_COLOURS))

    def __len__(self) -> int:
        return len(planner_names()) + len(VARIANT_COLOURS)


#: The colour of every planner's paths (from the registry; live).
PLANNER_COLOURS: Mapping[str, Colour] = _Colours()


@dataclass(frozen=True)
class CostmapPalette:
    """Colours of a costmap picture, shared by every picture and frame of the project.

    The graded band (costs 1..252) shades from ``band_far`` (cost 1) to ``band_near``
    (cost 252) along the square root of the cost, so faint costs still show.
    """

    free: Colour = (246, 246, 242)
    band_far: Colour = (250, 236, 208)
    band_near: Colour = (242, 168, 112)
    inscribed: Colour = (228, 150, 150)
    lethal: Colour = (70, 70, 80)
    unknown: Colour = (150, 150, 162)


PALETTE = CostmapPalette()


def costmap_rgb(
    costmap: Costmap | ArrayLike, *, scale: int = 1, palette: CostmapPalette = PALETTE
) -> NDArray[np.uint8]:
    """An RGB picture of a costmap (or a uint8 cost grid), north up: image row 0 is the
    costmap's last row. Shape (H * scale, W * scale, 3).

    Examples
    --------
    >>> import numpy as np
    >>> cm = Costmap.from_occupancy(np.eye(4, dtype=bool))
    >>> img = costmap_rgb(cm, scale=2)
    >>> img.shape, img[7, 0].tolist() == list(PALETTE.lethal)
    ((8, 8, 3), True)
    """
    c = np.asarray(costmap.costs if isinstance(costmap, Costmap) else costmap)
    if c.ndim != 2 or c.dtype != np.uint8:
        raise ValueError(f"expected a Costmap or a 2-D uint8 cost grid, got {c.dtype} {c.shape}")
    far = np.array(palette.band_far, dtype=np.float64)
    near = np.array(palette.band_near, dtype=np.float64)
    t = np.sqrt(np.clip((c.astype(np.float64) - 1.0) / 251.0, 0.0, 1.0))
    rgb = (far + (near - far) * t[..., None]).round().astype(np.uint8)
    for value, colour in (
        (0, palette.free),
        (INSCRIBED, palette.inscribed),
        (LETHAL, palette.lethal),
        (UNKNOWN, palette.unknown),
    ):
        rgb[c == value] = colour
    rgb = np.flipud(rgb)
    if scale > 1:
        rgb = np.repeat(np.repeat(rgb, scale, axis=0), scale, axis=1)
    return np.ascontiguousarray(rgb)


def _pixels(shape: tuple[int, int], cells: NDArray[np.int64], scale: int) -> NDArray[np.int64]:
    """Pixel (row, col) of cell centres in an image of ``shape`` (north up)."""
    h = shape[0] // scale
    rows = (h - 1 - cells[:, 0]) * scale + scale // 2
    cols = cells[:, 1] * scale + scale // 2
    return np.stack([rows, cols], axis=1)


def tint(
    img: NDArray[np.uint8], mask: ArrayLike, colour: Colour, alpha: float = 0.35, *, scale: int = 1
) -> None:
    """Blend ``colour`` into the pixels of the cells where ``mask`` (H, W) is True, in place."""
    m = np.flipud(np.asarray(mask, dtype=bool))
    if scale > 1:
        m = np.repeat(np.repeat(m, scale, axis=0), scale, axis=1)
    sel = img[m].astype(np.float32)
    img[m] = (sel * (1 - alpha) + np.asarray(colour, np.float32) * alpha).astype(np.uint8)


def draw_polyline(
    img: NDArray[np.uint8], cells: ArrayLike, colour: Colour, *, width: int = 1, scale: int = 1
) -> None:
    """Draw straight segments through cells ``(row, col)``, ``width`` pixels wide, in place."""
    pts = _pixels(img.shape[:2], np.asarray(cells, dtype=np.int64).reshape(-1, 2), scale)
    if len(pts) == 0:
        return
    segs = [pts[:1]]
    for a, b in itertools.pairwise(pts):
        n = int(max(abs(b - a).max(), 1))
        t = np.linspace(0.0, 1.0, n + 1)[:, None]
        segs.append(np.rint(a + (b - a) * t).astype(np.int64))
    p = np.concatenate(segs)
    r = width // 2
    h, w = img.shape[:2]
    for dr in range(-r, width - r):
        for dc in range(-r, width - r):
            q = p + np.array([dr, dc])
            ok = (q[:, 0] >= 0) & (q[:, 0] < h) & (q[:, 1] >= 0) & (q[:, 1] < w)
            img[q[ok, 0], q[ok, 1]] = colour


def draw_marker(
    img: NDArray[np.uint8], cell: ArrayLike, colour: Colour, *, radius: int = 4, scale: int = 1
) -> None:
    """Draw a filled disc of ``radius`` pixels at a cell, in place."""
    ((pr, pc),) = _pixels(img.shape[:2], np.asarray(cell, dtype=np.int64).reshape(1, 2), scale)
    h, w = img.shape[:2]
    rr, cc = np.ogrid[:h, :w]
    img[(rr - pr) ** 2 + (cc - pc) ** 2 <= radius**2] = colour


def plan_picture(
    costmap: Costmap,
    results: Sequence[PlanResult],
    *,
    scale: int = 1,
    width: int = 2,
    show_searched: bool = False,
    waypoints: bool = False,
) -> NDArray[np.uint8]:
    """The costmap with each result's path in its planner's colour, start green, goal red.

    ``show_searched`` tints the cells each search labelled (results made with
    ``record_search=True``). ``waypoints`` draws the smoothed polyline instead of the path.

    Examples
    --------
    >>> import numpy as np, planners
    >>> cm = Costmap.from_occupancy(np.zeros((30, 30), bool))
    >>> r = planners.plan(cm, (2, 2), (27, 20))
    >>> plan_picture(cm, [r], scale=2).shape
    (60, 60, 3)
    """
    img = costmap_rgb(costmap, scale=scale)
    for r in results:
        colour = PLANNER_COLOURS.get(r.planner, (0, 0, 0))
        if show_searched and r.searched is not None:
            tint(img, r.searched, colour, 0.3, scale=scale)
    for r in results:
        colour = PLANNER_COLOURS.get(r.planner, (0, 0, 0))
        draw_polyline(img, r.waypoints if waypoints else r.path, colour, width=width, scale=scale)
    if results:
        draw_marker(img, results[0].path[0], (0, 170, 0), radius=max(3, 2 * width), scale=scale)
        draw_marker(img, results[0].path[-1], (200, 0, 0), radius=max(3, 2 * width), scale=scale)
    return img


def save_png(img: NDArray[np.uint8], path: str | os.PathLike[str]) -> Path:
    """Write an RGB uint8 image to a PNG file (via a temporary name, then renamed)."""
    from PIL import Image

    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    pic = Image.fromarray(np.ascontiguousarray(img, dtype=np.uint8), "RGB")
    return write_atomic(p, lambda fh: pic.save(fh, format="PNG"))
