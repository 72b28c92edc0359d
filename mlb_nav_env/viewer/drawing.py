"""Drawing a viewer frame: numpy pixels (map, paths, panel shapes) plus text labels.

The map picture comes from :mod:`planners.pictures` (the project's palette, north up),
shelves in the map view from :data:`warehouses.preview.SHELF_COLORS`. Paths are drawn in
:data:`planners.pictures.PLANNER_COLOURS`: each raw path as a band, the first planner's
widest, so paths that coincide show as nested stripes; each smoothed path as a thin darker
line with dots at its waypoints. What changes rarely is cached (the map picture per
costmap and view, the paths per plan), so a redraw copies a layer and draws the panel.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from planners import LETHAL, UNKNOWN, cost_name
from planners.pictures import PLANNER_COLOURS, costmap_rgb, draw_polyline
from warehouses import SHELF_COLORS

from ..rendering import COLOURS, Label
from .layout import BUTTONS, Rect, ScreenLayout
from .results import COLUMNS, Grade
from .sources import PLANNERS
from .state import KEYS, Viewer, ViewerState

__all__ = ["FrameDrawer"]

RGB = tuple[int, int, int]
PANEL_BG: RGB = (236, 236, 230)
TEXT: RGB = (25, 25, 30)
MUTED: RGB = (90, 90, 100)
ERROR: RGB = (185, 20, 20)
BORDER: RGB = (120, 120, 130)
BUTTON: RGB = (250, 250, 247)
START: RGB = (0, 165, 175)
GOAL: RGB = (25, 25, 25)
GRADE_COLOURS: dict[Grade, RGB] = {
    Grade.GOOD: (190, 234, 196),
    Grade.MEDIUM: (255, 232, 150),
    Grade.POOR: (255, 196, 200),
}
BUTTON_TEXT = {"plan": "Plan (P)", "clear": "Clear (C)", "view": "View (V)",
               "save": "Save (S)", "load": "Load (L)"}


def _pool(a: NDArray[Any], k: int) -> NDArray[Any]:
    """Max over k x k blocks (the map picture of a map larger than the screen)."""
    if k == 1:
        return a
    h, w = a.shape
    H, W = -(-h // k) * k, -(-w // k) * k
    pad = np.zeros((H, W), a.dtype)
    pad[:h, :w] = a
    return pad.reshape(H // k, k, W // k, k).max(axis=(1, 3))


def _corners(path: NDArray[np.int64]) -> NDArray[np.int64]:
    """The points of an 8-connected path where it turns (same pixels, far fewer segments)."""
    if len(path) < 3:
        return path
    d = np.diff(path, axis=0)
    turn = np.any(d[1:] != d[:-1], axis=1)
    return path[np.concatenate([[True], turn, [True]])]


def _darker(c: RGB, f: float = 0.55) -> RGB:
    return (int(c[0] * f), int(c[1] * f), int(c[2] * f))


def _discs(img: NDArray[np.uint8], lay: ScreenLayout, cells: NDArray[np.int64], colour: RGB,
           radius: int) -> None:
    """Filled discs of ``radius`` [px] at cells (row, col) of a map layer, in place.

    (:func:`planners.pictures.draw_marker` masks the whole image per disc; this stamps
    every disc at once.)"""
    m = lay.map_rect
    pts = np.array([lay.pixel_of(c) for c in np.asarray(cells).reshape(-1, 2)], np.int64)
    if len(pts) == 0:
        return
    pts -= (m.x, m.y)
    h, w = img.shape[:2]
    for dy in range(-radius, radius + 1):
        for dx in range(-radius, radius + 1):
            if dx * dx + dy * dy > radius * radius:
                continue
            x, y = pts[:, 0] + dx, pts[:, 1] + dy
            ok = (x >= 0) & (x < w) & (y >= 0) & (y < h)
            img[y[ok], x[ok]] = colour


def _fill(img: NDArray[np.uint8], r: Rect, colour: RGB) -> None:
    img[r.slices] = colour


def _box(img: NDArray[np.uint8], r: Rect, colour: RGB, border: RGB = BORDER) -> None:
    _fill(img, r, border)
    _fill(img, Rect(r.x + 1, r.y + 1, r.w - 2, r.h - 2), colour)


class FrameDrawer:
    """Draws :class:`Viewer` states; keeps the map and path layers between frames."""

    def __init__(self) -> None:
        self._maps: dict[tuple[Any, ...], NDArray[np.uint8]] = {}  # both views of a map
        self._map_key: tuple[Any, ...] | None = None
        self._paths_key: tuple[Any, ...] | None = None
        self._paths: NDArray[np.uint8] | None = None

    # -- layers ----------------------------------------------------------------------------
    def map_layer(self, s: ViewerState, lay: ScreenLayout) -> NDArray[np.uint8]:
        """The map (or costmap) picture, display size, north up (cached)."""
        key = (s.source, s.costmap, s.view, lay.scale, lay.step)  # compared by identity
        img = self._maps.get(key)
        if img is None:
            if len(self._maps) >= 2:
                self._maps.pop(next(iter(self._maps)))
            if s.view == "costmap":
                img = costmap_rgb(_pool(s.costmap.costs, lay.step), scale=lay.scale)
            else:
                grid = np.zeros(s.source.shape, np.uint8)
                grid[s.source.unknown] = UNKNOWN
                grid[s.source.occupancy] = LETHAL
                img = costmap_rgb(_pool(grid, lay.step), scale=lay.scale)
                if s.source.shelves:
                    kinds = np.zeros(s.source.shape, np.uint8)
                    order = list(SHELF_COLORS)
                    for kind, rows, cols in s.source.shelves:
                        kinds[rows, cols] = order.index(kind) + 1
                    k = np.flipud(_pool(kinds, lay.step))
                    k = np.repeat(np.repeat(k, lay.scale, 0), lay.scale, 1)
                    for i, kind in enumerate(order):
                        img[k == i + 1] = SHELF_COLORS[kind]
            self._maps[key] = img
        self._map_key = key
        return img

    def paths_layer(self, s: ViewerState, lay: ScreenLayout) -> NDArray[np.uint8]:
        """The map layer with the paths, start and goal (cached per plan and clicks)."""
        base = self.map_layer(s, lay)
        key = (self._map_key, s.runs, s.start, s.goal)
        old = self._paths_key
        if old is not None and old[0] == key[0] and old[1] is s.runs and old[2:] == key[2:] \
                and self._paths is not None:
            return self._paths
        img = base.copy()
        found = [r for r in s.runs if r.result is not None]
        k, sc = lay.step, lay.scale
        ring = max(1, sc)
        n = len(found)
        for i, run in enumerate(found):
            width = 2 * ring * (n - i)
            path = _corners(run.result.path // k)  # type: ignore[union-attr]
            draw_polyline(img, path, PLANNER_COLOURS[run.key], width=width, scale=sc)
        for run in found:
            dark = _darker(PLANNER_COLOURS[run.key])
            wp = run.result.waypoints  # type: ignore[union-attr]
            draw_polyline(img, wp // k, dark, width=max(1, sc // 2), scale=sc)
            _discs(img, lay, wp[1:-1], dark, max(2, sc))
        rad = max(7, 2 * sc)
        for cell, colour in ((s.start, START), (s.goal, GOAL)):
            if cell is not None:
                _discs(img, lay, np.array(cell), (255, 255, 255), rad + 2)
                _discs(img, lay, np.array(cell), colour, rad)
        self._paths, self._paths_key = img, key
        return img

    # -- the frame -------------------------------------------------------------------------
    def draw(self, viewer: Viewer) -> tuple[NDArray[np.uint8], list[Label]]:
        """The frame's pixels (H, W, 3) and its text."""
        s, lay = viewer.state, viewer.layout
        w, h = lay.size
        img = np.empty((h, w, 3), np.uint8)
        img[:] = COLOURS["letterbox"]
        m = lay.map_rect
        img[m.slices] = self.paths_layer(s, lay)
        labels: list[Label] = []
        if s.hover is not None:
            self._hover_box(img, lay, s.hover)
        _fill(img, lay.panel_rect, PANEL_BG)
        self._controls(img, labels, s, lay)
        self._results(img, labels, s, lay)
        self._footer(img, labels, viewer, lay)
        return img, labels

    @staticmethod
    def _hover_box(img: NDArray[np.uint8], lay: ScreenLayout, cell: tuple[int, int]) -> None:
        x, y = lay.pixel_of(cell)
        r = max(4, lay.scale)
        m = lay.map_rect
        x0, x1 = max(x - r, m.x), min(x + r, m.x + m.w - 1)
        y0, y1 = max(y - r, m.y), min(y + r, m.y + m.h - 1)
        img[y0, x0:x1 + 1] = img[y1, x0:x1 + 1] = (0, 0, 0)
        img[y0:y1 + 1, x0] = img[y0:y1 + 1, x1] = (0, 0, 0)

    def _controls(self, img: NDArray[np.uint8], labels: list[Label], s: ViewerState,
                  lay: ScreenLayout) -> None:
        x = lay.left
        h, w = s.source.shape
        labels.append(Label("MLB A* planner viewer", (x, 10), TEXT, 26, bold=True))
        labels.append(Label(f"{s.source.name}: {h} x {w} cells, {s.source.resolution:g} m/cell"
                            f"  [{s.view} view]", (x, 36), MUTED, 18))
        for i, p in enumerate(PLANNERS):
            row = lay.planner_row(i)
            box = Rect(row.x, row.y + 4, 16, 16)
            _box(img, box, (255, 255, 255))
            if p.key in s.chosen:
                _fill(img, Rect(box.x + 4, box.y + 4, 8, 8), TEXT)
            _fill(img, Rect(row.x + 26, row.y + 9, 28, 6), PLANNER_COLOURS[p.key])
            labels.append(Label(f"{i + 1}  {p.label}", (row.x + 62, row.y + 5), TEXT, 20))
        radius = s.radius if s.slider_drag is None else s.slider_drag
        labels.append(Label(f"Inflation radius: {radius} cells  (0..20, [ and ])", (x, 204),
                            TEXT, 20))
        sl = lay.slider
        _fill(img, Rect(sl.x, sl.y + sl.h // 2 - 2, sl.w, 4), BORDER)
        for v in range(0, 21, 5):
            _fill(img, Rect(lay.slider_x(v), sl.y + sl.h // 2 + 3, 1, 5), BORDER)
        kx = lay.slider_x(radius)
        _box(img, Rect(kx - 5, sl.y, 11, sl.h), (80, 110, 200), TEXT)
        labels.append(Label(str(radius), (sl.x + sl.w + 14, sl.y + 2), TEXT, 20, bold=True))
        for name in BUTTONS:
            b = lay.button(name)
            _box(img, b, BUTTON)
            labels.append(Label(BUTTON_TEXT[name], (b.x + b.w // 2, b.y + 7), TEXT, 18,
                                anchor="center"))

    def _results(self, img: NDArray[np.uint8], labels: list[Label], s: ViewerState,
                 lay: ScreenLayout) -> None:
        x = lay.left
        right = (190, 256, 324, 390, 426)
        y = lay.results_row(-1)
        labels.append(Label("Planner", (x, y), MUTED, 17, bold=True))
        for col, r in zip(COLUMNS, right, strict=True):
            labels.append(Label(col, (x + r, y), MUTED, 17, anchor="right", bold=True))
        if not s.panel.rows:
            labels.append(Label("Plan to fill this table.", (x, lay.results_row(0)), MUTED, 18))
        for i, row in enumerate(s.panel.rows):
            y = lay.results_row(i)
            _fill(img, Rect(x, y + 4, 4, 12), PLANNER_COLOURS[row.key])
            labels.append(Label(row.label, (x + 8, y + 2), TEXT, 18))
            if row.error is not None:
                labels.append(Label("no path", (x + right[0], y + 2), ERROR, 18, anchor="right"))
                continue
            _fill(img, Rect(x + 132, y, 62, 20), GRADE_COLOURS[row.time_grade])
            _fill(img, Rect(x + 198, y, 62, 20), GRADE_COLOURS[row.length_grade])
            for text, r in zip(row.cells, right, strict=True):
                labels.append(Label(text, (x + r, y + 2), TEXT, 18, anchor="right"))
        if s.panel.recommended is not None:
            y = lay.results_row(len(s.panel.rows)) + 4
            best = s.panel.row(s.panel.recommended)
            labels.append(Label(f"Recommended: {best.label}", (x, y), TEXT, 20, bold=True))
            labels.append(Label("(lowest 0.5 time + 0.5 length, normalised)",
                                (x + 196, y + 2), MUTED, 16))

    def _footer(self, img: NDArray[np.uint8], labels: list[Label], viewer: Viewer,
                lay: ScreenLayout) -> None:
        s, x = viewer.state, lay.left
        y = 474
        # Legend.
        for i, p in enumerate(PLANNERS):  # the nested bands of coinciding raw paths
            _fill(img, Rect(x + i, y + 2 + i, 30 - 2 * i, 15 - 2 * i), PLANNER_COLOURS[p.key])
        labels.append(Label("raw path", (x + 36, y + 2), TEXT, 17))
        _fill(img, Rect(x + 110, y + 9, 28, 1), TEXT)
        _fill(img, Rect(x + 122, y + 7, 5, 5), TEXT)
        labels.append(Label("smoothed (darker)", (x + 144, y + 2), TEXT, 17))
        _fill(img, Rect(x + 276, y + 3, 12, 12), START)
        labels.append(Label("start", (x + 294, y + 2), TEXT, 17))
        _fill(img, Rect(x + 344, y + 3, 12, 12), GOAL)
        labels.append(Label("goal", (x + 362, y + 2), TEXT, 17))
        # Hover readout.
        y = 502
        if s.hover is not None:
            cm = s.costmap
            hx, hy = cm.cell_to_world(s.hover)
            v = int(cm.costs[s.hover])
            labels.append(Label(f"Mouse: x = {hx:.2f} m, y = {hy:.2f} m", (x, y), TEXT, 19))
            labels.append(Label(f"cell (row {s.hover[0]}, col {s.hover[1]}), cost {v} "
                                f"({cost_name(v)})", (x, y + 20), TEXT, 19))
        else:
            labels.append(Label("Mouse: off the map", (x, y), MUTED, 19))
        # Message, progress or the load prompt.
        y = 548
        if s.progress is not None:
            frac, what = s.progress
            _box(img, Rect(x, y + 22, 400, 12), (255, 255, 255))
            _fill(img, Rect(x + 1, y + 23, max(1, round(398 * frac)), 10), (80, 110, 200))
            labels.append(Label(what + " ...", (x, y), TEXT, 19))
        elif s.prompt is not None:
            _box(img, Rect(x, y - 2, 408, 24), (255, 255, 255))
            labels.append(Label(f"Load map: {s.prompt}_", (x + 4, y + 2), TEXT, 19))
        else:
            for j, line in enumerate(_wrap(s.message, 58)[:2]):
                labels.append(Label(line, (x, y + 20 * j), ERROR if s.error else TEXT, 19))
        # Keys.
        y = 596
        labels.append(Label("Keys", (x, y), MUTED, 17, bold=True))
        for i, (key, what) in enumerate(KEYS):
            col, row = i % 3, i // 3
            labels.append(Label(f"{key}: {what}", (x + col * 138, y + 20 + 19 * row), MUTED, 17))


def _wrap(text: str, width: int) -> list[str]:
    """Split text into lines of at most ``width`` characters at spaces."""
    lines: list[str] = []
    line = ""
    for word in text.split():
        if line and len(line) + 1 + len(word) > width:
            lines.append(line)
            line = word
        else:
            line = f"{line} {word}" if line else word
    if line:
        lines.append(line)
    return lines
