"""Pictures of warehouses: the costmap, shelves coloured by kind, named places marked.

numpy draws the frame (an ``(H, W, 3)`` uint8 array, first row = north); Pillow only adds
markers and the legend and writes PNG files. Nothing here imports pygame.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from planners.files import write_atomic
from planners.pictures import PALETTE, costmap_rgb

from .layout import Layout, PlaceKind, ShelfKind
from .raster import cells_argument, shelf_cells

if TYPE_CHECKING:
    import planners

    from .rosmap import RosMap

__all__ = ["PLACE_COLORS", "SHELF_COLORS", "render", "save_preview"]

RGB = tuple[int, int, int]


SHELF_COLORS: dict[ShelfKind, RGB] = {
    ShelfKind.LARGE_SHELF: (196, 112, 40),
    ShelfKind.SMALL_SHELF: (60, 100, 185),
    ShelfKind.OBJECT_AREA: (70, 155, 80),
}
"""Fill colour of each shelf kind."""

PLACE_COLORS: dict[PlaceKind, RGB] = {
    PlaceKind.DOCK: (140, 60, 170),
    PlaceKind.PICK_STATION: (220, 40, 40),
    PlaceKind.CHARGER: (240, 190, 20),
}
"""Marker colour of each place kind."""

QUERY_COLORS: dict[str, RGB] = {
    "long": (210, 30, 30),
    "medium": (30, 150, 40),
    "short": (30, 70, 220),
}


def _as_costmap(
    source: Layout | planners.Costmap | RosMap,
    resolution: float,
    inflation_cells: int,
    inscribed_radius: float,
) -> planners.Costmap:
    import planners

    from .rosmap import RosMap

    if isinstance(source, Layout):
        return source.to_costmap(resolution, inflation_cells, inscribed_radius)
    if isinstance(source, RosMap):
        return source.to_costmap(inflation_cells, inscribed_radius)
    if isinstance(source, planners.Costmap):
        return source
    raise TypeError(f"expected a Layout, a Costmap or a RosMap, got {type(source).__name__}")


def _font(size: int) -> Any:
    from PIL import ImageFont

    try:
        return ImageFont.load_default(size=size)
    except (TypeError, OSError, ImportError):  # Pillow without FreeType
        return ImageFont.load_default()


def render(
    source: Layout | planners.Costmap | RosMap,
    *,
    resolution: float = 0.05,
    inflation_cells: int = 5,
    inscribed_radius: float = 0.0,
    costmap: planners.Costmap | None = None,
    show_places: bool = True,
    show_queries: bool = False,
    legend: bool = True,
    scale: int = 1,
    inflation_radius: int | None = None,
) -> NDArray[np.uint8]:
    """Draw a warehouse: its costmap, its shelves by kind and its named places.

    Parameters
    ----------
    source : Layout, planners.Costmap or RosMap
        What to draw. A costmap or a map is drawn as its costs alone.
    resolution : float
        Cell size [m/cell] used to rasterise a layout.
    inflation_cells, inscribed_radius
        Inflation of a layout or map [cells], inscribed radius [m]; see
        :meth:`Layout.to_costmap`. (``inflation_radius=``, the old name of
        ``inflation_cells``, still works, with a DeprecationWarning.)
    costmap : planners.Costmap, optional
        A costmap of ``source`` already built (saves building it again).
    show_places, show_queries, legend : bool
        Mark the places; draw the test queries (start dot, goal ring); add a legend strip.
    scale : int
        Pixels per cell, >= 1.

    Returns
    -------
    ndarray of uint8, shape (rows * scale (+ legend), cols * scale, 3)
        First row north.

    Examples
    --------
    >>> from warehouses import generate
    >>> render(generate("thesis"), legend=False).shape
    (600, 1000, 3)
    """
    from PIL import Image, ImageDraw

    if isinstance(scale, bool) or not isinstance(scale, (int, np.integer)) or scale < 1:
        raise ValueError(f"scale must be an int >= 1 pixels per cell, got {scale!r}")
    cells = cells_argument(inflation_cells, inflation_radius)
    cm = costmap if costmap is not None else _as_costmap(
        source, resolution, cells, inscribed_radius
    )
    img = costmap_rgb(cm)  # planners.pictures: the project's one costmap palette
    rows = img.shape[0]
    layout = source if isinstance(source, Layout) else None
    res = cm.resolution
    if layout is not None:
        for s in layout.shelves:
            rs, cs = shelf_cells(s, res)
            r0, r1 = rows - min(rs.stop, rows - 1), rows - max(rs.start, 1)  # keep the wall
            c0, c1 = max(cs.start, 1), min(cs.stop, img.shape[1] - 1)
            if r0 < r1 and c0 < c1:
                img[r0:r1, c0:c1] = SHELF_COLORS[s.kind]
                edge = np.asarray(SHELF_COLORS[s.kind]) * 0.6
                img[r0:r1, [c0, c1 - 1]] = edge
                img[[r0, r1 - 1], c0:c1] = edge
    if scale > 1:
        img = np.repeat(np.repeat(img, scale, axis=0), scale, axis=1)
    pic = Image.fromarray(img)
    draw = ImageDraw.Draw(pic)
    px = scale / res  # pixels per metre
    height_px = img.shape[0]
    ox, oy = cm.origin

    def to_px(x: float, y: float) -> tuple[float, float]:
        return ((x - ox) * px, height_px - (y - oy) * px)

    def marker(kind: PlaceKind | str, x: float, y: float, r: float) -> None:
        u, v = to_px(x, y)
        if kind is PlaceKind.DOCK:
            draw.rectangle((u - r, v - r, u + r, v + r), fill=PLACE_COLORS[kind], outline=(0, 0, 0))
        elif kind is PlaceKind.PICK_STATION:
            draw.ellipse((u - r, v - r, u + r, v + r), fill=PLACE_COLORS[kind], outline=(0, 0, 0))
        elif kind is PlaceKind.CHARGER:
            pts = [(u, v - r * 1.2), (u + r, v), (u, v + r * 1.2), (u - r, v)]
            draw.polygon(pts, fill=PLACE_COLORS[kind], outline=(0, 0, 0))

    r_mark = max(3.0, 0.3 * px)
    if layout is not None and show_places:
        for p in layout.places:
            marker(p.kind, p.x, p.y, r_mark)
    if layout is not None and show_queries:
        font = _font(max(10, int(2.2 * r_mark)))
        for name, ((sx, sy), (gx, gy)) in layout.queries.items():
            col = QUERY_COLORS.get(name, (0, 0, 0))
            tag = name[:1].upper()
            for (u, v), start in ((to_px(sx, sy), True), (to_px(gx, gy), False)):
                box = (u - r_mark, v - r_mark, u + r_mark, v + r_mark)
                if start:
                    draw.ellipse(box, fill=col, outline=(0, 0, 0))
                else:
                    draw.ellipse(box, fill=(255, 255, 255), outline=col, width=2)
                label = tag + ("s" if start else "g")
                if u + 1.4 * r_mark + font.getlength(label) < pic.width:
                    draw.text((u + 1.4 * r_mark, v), label, fill=col, font=font, anchor="lm")
                else:
                    draw.text((u - 1.4 * r_mark, v), label, fill=col, font=font, anchor="rm")
    if legend:
        pic = _with_legend(pic, layout, show_queries)
    return np.asarray(pic.convert("RGB"))


def _with_legend(pic: Any, layout: Layout | None, show_queries: bool) -> Any:
    from PIL import Image, ImageDraw

    size = max(11, min(18, pic.width // 70))
    font = _font(size)
    items: list[tuple[str, object]] = []
    if layout is not None:
        items += [
            ("pallet rack", SHELF_COLORS[ShelfKind.LARGE_SHELF]),
            ("small shelf", SHELF_COLORS[ShelfKind.SMALL_SHELF]),
            ("object area", SHELF_COLORS[ShelfKind.OBJECT_AREA]),
        ]
    items += [("inflated band", PALETTE.band_near), ("wall / obstacle", PALETTE.lethal)]
    if layout is not None:
        items += [("dock", PlaceKind.DOCK), ("pick station", PlaceKind.PICK_STATION),
                  ("charger", PlaceKind.CHARGER)]
        if show_queries:
            items += [(f"query {k} ({k[:1].upper()}s start, {k[:1].upper()}g goal)",
                       ("query", QUERY_COLORS.get(k, (0, 0, 0)))) for k in layout.queries]
    pad, box = size // 2, size
    line_h = size + pad
    # Lay items out left to right, wrapping to more lines when needed.
    widths = [box + pad // 2 + int(font.getlength(t)) + 2 * pad for t, _ in items]
    lines, cur, x = [[]], 0, pad
    for i, wd in enumerate(widths):
        if x + wd > pic.width and lines[cur]:
            lines.append([])
            cur += 1
            x = pad
        lines[cur].append(i)
        x += wd
    strip = Image.new("RGB", (pic.width, len(lines) * line_h + pad), (255, 255, 255))
    d = ImageDraw.Draw(strip)
    for li, idx in enumerate(lines):
        x, y = pad, pad + li * line_h
        for i in idx:
            text, what = items[i]
            r = box / 2
            u, v = x + r, y + r
            if isinstance(what, PlaceKind):
                col = PLACE_COLORS[what]
                if what is PlaceKind.DOCK:
                    d.rectangle((u - r * 0.7, v - r * 0.7, u + r * 0.7, v + r * 0.7), fill=col,
                                outline=(0, 0, 0))
                elif what is PlaceKind.PICK_STATION:
                    d.ellipse((u - r * 0.7, v - r * 0.7, u + r * 0.7, v + r * 0.7), fill=col,
                              outline=(0, 0, 0))
                else:
                    d.polygon([(u, v - r), (u + r * 0.7, v), (u, v + r), (u - r * 0.7, v)],
                              fill=col, outline=(0, 0, 0))
            elif isinstance(what, tuple) and what and what[0] == "query":
                d.ellipse((u - r * 0.6, v - r * 0.6, u + r * 0.6, v + r * 0.6), fill=what[1])
            else:
                d.rectangle((x, y, x + box, y + box), fill=what, outline=(90, 90, 90))
            d.text((x + box + pad // 2, y + box / 2), text, fill=(20, 20, 20), font=font,
                   anchor="lm")
            x += widths[i]
    out = Image.new("RGB", (pic.width, pic.height + strip.height), (255, 255, 255))
    out.paste(pic.convert("RGB"), (0, 0))
    out.paste(strip, (0, pic.height))
    return out


def save_preview(
    source: Layout | planners.Costmap | RosMap, path: str | os.PathLike[str], **kwargs: object
) -> Path:
    """Render ``source`` (see :func:`render`, same keywords) and write it as a PNG file.

    The file is written under a temporary name and renamed, so it is never half-written.

    Examples
    --------
    >>> import tempfile, os
    >>> from warehouses import generate
    >>> p = save_preview(generate("open"), os.path.join(tempfile.mkdtemp(), "open.png"))
    >>> p.suffix
    '.png'
    """
    from PIL import Image

    out = Path(path)
    img = render(source, **kwargs)  # type: ignore[arg-type]
    write_atomic(out, lambda fh: Image.fromarray(img).save(fh, format="PNG", optimize=True))
    return out
