"""Where everything is on the screen: the map (cells to pixels and back) and the panel.

The map is drawn north up at an integer number of pixels per cell (``scale``), or, when
it is larger than :data:`MAP_MAX` pixels, with ``step`` cells per pixel (max-pooled, so
thin walls stay visible). The panel runs down the right-hand side.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["MAP_MAX", "PANEL_WIDTH", "Rect", "ScreenLayout"]

#: Largest map area (width, height) [px].
MAP_MAX = (1000, 680)
#: Width of the panel [px].
PANEL_WIDTH = 460
#: Smallest window height [px] (the panel's content).
MIN_HEIGHT = 680
#: Panel button names, left to right.
BUTTONS = ("plan", "clear", "view", "save", "load")


@dataclass(frozen=True)
class Rect:
    """A screen rectangle [px]: left, top, width, height."""

    x: int
    y: int
    w: int
    h: int

    def contains(self, px: int, py: int) -> bool:
        return self.x <= px < self.x + self.w and self.y <= py < self.y + self.h

    @property
    def slices(self) -> tuple[slice, slice]:
        """(rows, cols) of this rectangle in a frame array."""
        return slice(self.y, self.y + self.h), slice(self.x, self.x + self.w)


@dataclass(frozen=True)
class ScreenLayout:
    """The screen of a map of ``shape`` (rows, cols) cells.

    Examples
    --------
    >>> lay = ScreenLayout.for_map((600, 1000))
    >>> lay.size, lay.scale, lay.step
    ((1460, 680), 1, 1)
    >>> lay.cell_at(*lay.pixel_of((10, 20)))
    (10, 20)
    """

    shape: tuple[int, int]
    scale: int  # [px/cell]
    step: int  # [cells/px]
    map_rect: Rect
    size: tuple[int, int]  # window (width, height) [px]

    @classmethod
    def for_map(cls, shape: tuple[int, int]) -> ScreenLayout:
        h, w = int(shape[0]), int(shape[1])
        fit = min(MAP_MAX[0] / w, MAP_MAX[1] / h)
        if fit >= 1:
            scale, step = math.floor(fit), 1
        else:
            scale, step = 1, math.ceil(1 / fit)
        mw, mh = math.ceil(w / step) * scale, math.ceil(h / step) * scale
        height = max(mh, MIN_HEIGHT)
        map_rect = Rect(0, (height - mh) // 2, mw, mh)
        return cls((h, w), scale, step, map_rect, (mw + PANEL_WIDTH, height))

    # -- the map ---------------------------------------------------------------------------
    @property
    def display_shape(self) -> tuple[int, int]:
        """(rows, cols) of the (max-pooled) grid the map picture is drawn from."""
        return (math.ceil(self.shape[0] / self.step), math.ceil(self.shape[1] / self.step))

    def cell_at(self, px: int, py: int) -> tuple[int, int] | None:
        """The cell (row, col) under pixel (px, py), or None off the map."""
        m = self.map_rect
        if not m.contains(px, py):
            return None
        hd = self.display_shape[0]
        rd = hd - 1 - (py - m.y) // self.scale
        cd = (px - m.x) // self.scale
        k = self.step
        return (min(rd * k + k // 2, self.shape[0] - 1), min(cd * k + k // 2, self.shape[1] - 1))

    def pixel_of(self, cell: tuple[int, int]) -> tuple[int, int]:
        """The screen pixel (x, y) at the centre of a cell's picture."""
        m = self.map_rect
        hd = self.display_shape[0]
        rd, cd = int(cell[0]) // self.step, int(cell[1]) // self.step
        return (m.x + cd * self.scale + self.scale // 2, m.y + (hd - 1 - rd) * self.scale
                + self.scale // 2)

    # -- the panel -------------------------------------------------------------------------
    @property
    def panel_rect(self) -> Rect:
        return Rect(self.map_rect.w, 0, PANEL_WIDTH, self.size[1])

    @property
    def left(self) -> int:
        """x [px] where the panel's content starts."""
        return self.map_rect.w + 16

    def planner_row(self, i: int) -> Rect:
        """The tick-box row of the i-th planner (clickable)."""
        return Rect(self.left, 66 + 26 * i, 300, 24)

    @property
    def slider(self) -> Rect:
        """The inflation slider's track (clickable and draggable)."""
        return Rect(self.left + 8, 230, 360, 20)

    def slider_value(self, px: int, lo: int = 0, hi: int = 20) -> int:
        """The radius under x = ``px`` on the slider, clipped to lo..hi."""
        t = (px - self.slider.x) / max(self.slider.w - 1, 1)
        return int(min(max(round(lo + t * (hi - lo)), lo), hi))

    def slider_x(self, value: int, lo: int = 0, hi: int = 20) -> int:
        """x [px] of the knob at ``value``."""
        return self.slider.x + round((value - lo) / (hi - lo) * (self.slider.w - 1))

    def button(self, name: str) -> Rect:
        """The panel button ``name`` (one of :data:`BUTTONS`)."""
        i = BUTTONS.index(name)
        return Rect(self.left + i * 86, 262, 80, 28)

    def results_row(self, i: int) -> int:
        """y [px] of the i-th results line (-1: the header)."""
        return 330 + 22 * i

    def hit(self, px: int, py: int) -> str | None:
        """The widget under pixel (px, py): ``"map"``, ``"slider"``, ``"planner:<i>"``,
        ``"button:<name>"`` or None."""
        if self.map_rect.contains(px, py):
            return "map"
        s = self.slider
        if Rect(s.x - 8, s.y - 4, s.w + 16, s.h + 8).contains(px, py):
            return "slider"
        for i in range(5):
            if self.planner_row(i).contains(px, py):
                return f"planner:{i}"
        for name in BUTTONS:
            if self.button(name).contains(px, py):
                return f"button:{name}"
        return None
