"""Readers for Moving AI Lab grid benchmarks: ``.map`` grids and ``.scen`` scenario files.

Format (movingai.com): a ``.map`` has a header ``type octile``, ``height H``, ``width W``,
``map``, then H rows of W characters; ``.``, ``G`` and ``S`` are passable, the rest
(``@``, ``O``, ``T``, ``W``) blocked. A ``.scen`` starts with ``version 1``; each line has 9
TAB-separated columns ``bucket map width height start_x start_y goal_x goal_y optimal``,
x the column and y the row from the top-left.

Cells keep the file's rows: cell ``(row, col) = (y, x)``.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

__all__ = ["MovingAIFormatError", "Scenario", "read_movingai_map", "read_scenarios"]

PASSABLE = frozenset(".GS")
BLOCKED = frozenset("@OTW")


class MovingAIFormatError(ValueError):
    """A ``.map`` or ``.scen`` file is malformed; the message names the file and line."""


@dataclass(frozen=True)
class Scenario:
    """One line of a ``.scen`` file. ``start`` and ``goal`` are ``(row, col)`` cells."""

    bucket: int
    map_name: str
    width: int
    height: int
    start: tuple[int, int]
    goal: tuple[int, int]
    optimal_length: float


def read_movingai_map(path: str | os.PathLike[str]) -> NDArray[np.bool_]:
    """Read a ``.map`` file into an occupancy grid (True = blocked), shape (H, W).

    Examples
    --------
    >>> import tempfile, os
    >>> p = os.path.join(tempfile.mkdtemp(), "t.map")
    >>> _ = open(p, "w").write("type octile\\nheight 2\\nwidth 3\\nmap\\n.@.\\n...\\n")
    >>> read_movingai_map(p).astype(int).tolist()
    [[0, 1, 0], [0, 0, 0]]
    """
    p = Path(path)
    try:
        lines = p.read_text().splitlines()
    except OSError as e:
        raise MovingAIFormatError(f"{p}: cannot read ({e.strerror})") from e
    header: dict[str, str] = {}
    i = 0
    while i < len(lines) and lines[i].strip() != "map":
        parts = lines[i].split()
        if len(parts) == 2:
            header[parts[0]] = parts[1]
        elif parts:
            raise MovingAIFormatError(f"{p}:{i + 1}: bad header line {lines[i]!r}")
        i += 1
    if i == len(lines):
        raise MovingAIFormatError(f"{p}: no 'map' line ending the header")
    try:
        h, w = int(header["height"]), int(header["width"])
    except (KeyError, ValueError):
        raise MovingAIFormatError(f"{p}: header needs integer 'height' and 'width'") from None
    if h < 1 or w < 1:
        raise MovingAIFormatError(f"{p}: height and width must be >= 1, got {h} x {w}")
    if header.get("type", "octile") != "octile":
        raise MovingAIFormatError(f"{p}: map type {header['type']!r} is not 'octile'")
    rows = lines[i + 1 : i + 1 + h]
    if len(rows) != h:
        raise MovingAIFormatError(f"{p}: expected {h} map rows, found {len(rows)}")
    grid = np.zeros((h, w), dtype=bool)
    for r, row in enumerate(rows):
        row = row.rstrip("\r")
        if len(row) != w:
            raise MovingAIFormatError(f"{p}:{i + 2 + r}: row has {len(row)} cells, expected {w}")
        bad = set(row) - PASSABLE - BLOCKED
        if bad:
            raise MovingAIFormatError(f"{p}:{i + 2 + r}: unknown terrain {sorted(bad)}")
        grid[r] = [ch not in PASSABLE for ch in row]
    return grid


def read_scenarios(path: str | os.PathLike[str]) -> list[Scenario]:
    """Read a ``.scen`` file (version 1) into a list of :class:`Scenario`."""
    p = Path(path)
    try:
        lines = p.read_text().splitlines()
    except OSError as e:
        raise MovingAIFormatError(f"{p}: cannot read ({e.strerror})") from e
    if not lines or not lines[0].startswith("version"):
        raise MovingAIFormatError(f"{p}:1: expected a 'version 1' line")
    out: list[Scenario] = []
    for n, line in enumerate(lines[1:], start=2):
        if not line.strip():
            continue
        cols = line.split("\t")
        if len(cols) != 9:
            raise MovingAIFormatError(f"{p}:{n}: expected 9 TAB-separated columns, got {len(cols)}")
        try:
            b, w, h, sx, sy, gx, gy = (int(cols[k]) for k in (0, 2, 3, 4, 5, 6, 7))
            opt = float(cols[8])
        except ValueError:
            raise MovingAIFormatError(f"{p}:{n}: non-numeric column in {line!r}") from None
        out.append(Scenario(b, cols[1], w, h, (sy, sx), (gy, gx), opt))
    return out
