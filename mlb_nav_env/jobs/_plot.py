"""Small charts drawn with pillow (no matplotlib): line charts and bar charts as RGB arrays."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

Colour = tuple[int, int, int]
_AXIS: Colour = (60, 60, 60)
_GRID: Colour = (225, 225, 225)


def _ticks(lo: float, hi: float, n: int = 5) -> list[float]:
    if not math.isfinite(lo) or not math.isfinite(hi) or hi <= lo:
        return [lo]
    step = 10 ** math.floor(math.log10((hi - lo) / n))
    for m in (1, 2, 5, 10):
        if (hi - lo) / (m * step) <= n:
            step *= m
            break
    first = math.ceil(lo / step) * step
    return [first + i * step for i in range(int((hi - first) / step + 1e-9) + 1)]


def _fmt(v: float) -> str:
    if v == 0:
        return "0"
    if abs(v) >= 1e4 or abs(v) < 1e-2:
        return f"{v:.0e}" if abs(v) < 1e-2 else f"{v / 1e3:g}k"
    return f"{v:g}"


def _panel(draw, box: tuple[int, int, int, int], title: str, xlim: tuple[float, float],
           ylim: tuple[float, float], xlabel: str, ylabel: str,
           xticks: bool = True):
    """Axes, grid and labels in ``box`` = (left, top, right, bottom) [px]; returns the
    mapping (x, y) -> pixels."""
    x0, y0, x1, y1 = box
    (xa, xb), (ya, yb) = xlim, ylim
    if xb <= xa:
        xb = xa + 1.0
    if yb <= ya:
        yb = ya + 1.0

    def to_px(x: float, y: float) -> tuple[float, float]:
        return (x0 + (x - xa) / (xb - xa) * (x1 - x0), y1 - (y - ya) / (yb - ya) * (y1 - y0))

    for t in _ticks(ya, yb):
        _, py = to_px(xa, t)
        draw.line([(x0, py), (x1, py)], fill=_GRID)
        draw.text((x0 - 6, py), _fmt(t), fill=_AXIS, anchor="rm")
    if xticks:
        for t in _ticks(xa, xb):
            px, _ = to_px(t, ya)
            draw.line([(px, y1), (px, y1 + 4)], fill=_AXIS)
            draw.text((px, y1 + 6), _fmt(t), fill=_AXIS, anchor="ma")
    draw.rectangle(box, outline=_AXIS)
    draw.text(((x0 + x1) / 2, y0 - 8), title, fill=(0, 0, 0), anchor="md")
    draw.text(((x0 + x1) / 2, y1 + 22), xlabel, fill=_AXIS, anchor="ma")
    draw.text((x0, y0 - 8), ylabel, fill=_AXIS, anchor="ld")
    return to_px


def line_charts(panels: Sequence[tuple[str, str, Sequence[tuple[str, Sequence[float],
                                                                 Sequence[float], Colour]]]],
                xlabel: str, size: tuple[int, int] = (900, 360)) -> NDArray[np.uint8]:
    """Side-by-side line charts.

    ``panels`` holds ``(title, ylabel, series)``; each series is ``(label, x, y, colour)``.
    """
    from PIL import Image, ImageDraw

    w, h = size
    img = Image.new("RGB", size, (255, 255, 255))
    draw = ImageDraw.Draw(img)
    n = max(1, len(panels))
    pw = w // n
    for k, (title, ylabel, series) in enumerate(panels):
        xs = [float(v) for _, x, _, _ in series for v in x]
        ys = [float(v) for _, _, y, _ in series for v in y if math.isfinite(float(v))]
        xlim = (min(xs, default=0.0), max(xs, default=1.0))
        ylim = (min(min(ys, default=0.0), 0.0), max(ys, default=1.0))
        box = (k * pw + 60, 40, (k + 1) * pw - 20, h - 50)
        to_px = _panel(draw, box, title, xlim, ylim, xlabel, ylabel)
        for i, (label, x, y, colour) in enumerate(series):
            pts = [to_px(float(a), float(b)) for a, b in zip(x, y, strict=True)
                   if math.isfinite(float(b))]
            if len(pts) > 1:
                draw.line(pts, fill=colour, width=2)
            for px, py in pts:
                draw.ellipse([px - 2, py - 2, px + 2, py + 2], fill=colour)
            draw.text((box[0] + 8, box[1] + 8 + 14 * i), label, fill=colour)
    return np.asarray(img)


def bar_charts(labels: Sequence[str], panels: Sequence[tuple[str, str, Sequence[float]]],
               colours: Sequence[Colour], size: tuple[int, int] = (900, 360)
               ) -> NDArray[np.uint8]:
    """Side-by-side bar charts of the same categories; ``panels`` holds
    ``(title, ylabel, values)``."""
    from PIL import Image, ImageDraw

    w, h = size
    img = Image.new("RGB", size, (255, 255, 255))
    draw = ImageDraw.Draw(img)
    n = max(1, len(panels))
    pw = w // n
    m = max(1, len(labels))
    for k, (title, ylabel, values) in enumerate(panels):
        vals = [float(v) if math.isfinite(float(v)) else 0.0 for v in values]
        box = (k * pw + 60, 40, (k + 1) * pw - 20, h - 70)
        to_px = _panel(draw, box, title, (0.0, float(m)), (0.0, max(vals, default=1.0) * 1.1),
                       "", ylabel, xticks=False)
        for i, (label, v) in enumerate(zip(labels, vals, strict=True)):
            left, top = to_px(i + 0.15, v)
            right, bottom = to_px(i + 0.85, 0.0)
            draw.rectangle([left, top, right, bottom], fill=tuple(colours[i]))
            draw.text(((left + right) / 2, top - 2), f"{v:.3g}", fill=_AXIS, anchor="md")
            draw.text(((left + right) / 2, box[3] + 6), label, fill=_AXIS, anchor="ma")
    return np.asarray(img)
