"""What the viewer reacts to: plain dataclasses, and the ``--script`` file format.

Screen events (``PointerDown``, ``PointerUp``, ``PointerMove``, ``KeyPress``) come from the
window; the viewer turns them into commands (``ClickCell``, ``SetRadius``, ``Plan``, ...)
through the screen layout. Scripts may use either kind.

Script format (``--script FILE``): JSON lines, one event per line; blank lines and lines
starting with ``#`` are skipped. Each line is an object with one of these keys:

=====================  ==============================================================
``{"click": [x, y]}``      click the map at (x, y) [m]: the start, then the goal
``{"click_cell": [r, c]}`` the same at cell (row, col)
``{"hover": [x, y]}``      move the mouse over (x, y) [m] (``"hover_cell"``: a cell)
``{"key": "p"}``           press a key (pygame's key names: ``"p"``, ``"]"``, ``"return"``)
``{"press": [px, py]}``    click the screen at pixel (px, py) (buttons, tick boxes, slider)
``{"radius": 8}``          set the inflation radius [cells] (rebuilds costmap and landmarks)
``{"planners": [...]}``    choose exactly these planners (``"mlb_astar"``, ``"astar"``,
                           ``"bidirectional_astar"``, ``"dijkstra"``, ``"mlb_astar[thesis]"``)
``{"view": "costmap"}``    show ``"map"`` or ``"costmap"``
``{"plan": true}``         run the chosen planners; ``{"clear": true}`` clears
``{"load": "map.yaml"}``   load a ROS map_server YAML (a path relative to the script file)
``{"layout": "open"}``     load a generated layout by name
``{"screenshot": "a.png"}``  save the current frame (a path relative to the script file)
=====================  ==============================================================

Examples
--------
>>> parse_script('{"click": [1.5, 2.0]}\\n# a comment\\n{"key": "p"}')
[ClickWorld(x=1.5, y=2.0), KeyPress(key='p', text='p')]
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path

__all__ = [
    "Clear",
    "ClickCell",
    "ClickWorld",
    "Event",
    "HoverCell",
    "HoverWorld",
    "KeyPress",
    "LoadLayout",
    "LoadMap",
    "Plan",
    "PointerDown",
    "PointerMove",
    "PointerUp",
    "Quit",
    "Screenshot",
    "SetPlanners",
    "SetRadius",
    "SetView",
    "TogglePlanner",
    "ToggleView",
    "load_script",
    "parse_script",
]


# -- the positions events carry ---------------------------------------------------------
@dataclass(frozen=True)
class _Pixel:
    x: int  # [px] from the left
    y: int  # [px] from the top


@dataclass(frozen=True)
class _Cell:
    row: int
    col: int


@dataclass(frozen=True)
class _World:
    x: float  # [m]
    y: float  # [m]


# -- screen events -------------------------------------------------------------------------
@dataclass(frozen=True)
class PointerDown(_Pixel):
    """The left mouse button went down at pixel (x, y) [px]."""


@dataclass(frozen=True)
class PointerUp(_Pixel):
    """The left mouse button went up at pixel (x, y) [px]."""


@dataclass(frozen=True)
class PointerMove(_Pixel):
    """The mouse moved to pixel (x, y) [px]; ``held``: with the left button down."""

    held: bool = False


@dataclass(frozen=True)
class KeyPress:
    """A key: pygame's key name (``"p"``, ``"["``, ``"return"``) and the typed text."""

    key: str
    text: str = ""


# -- commands ------------------------------------------------------------------------------
@dataclass(frozen=True)
class ClickCell(_Cell):
    """Place the start (or, when the start is set, the goal) at cell (row, col)."""


@dataclass(frozen=True)
class ClickWorld(_World):
    """:class:`ClickCell` at the cell containing (x, y) [m]."""


@dataclass(frozen=True)
class HoverCell(_Cell):
    """The mouse is over cell (row, col)."""


@dataclass(frozen=True)
class HoverWorld(_World):
    """The mouse is over (x, y) [m]."""


@dataclass(frozen=True)
class SetRadius:
    """Set the inflation radius [cells], 0..20; rebuilds the costmap and landmarks."""

    radius: int


@dataclass(frozen=True)
class TogglePlanner:
    """Tick or untick a planner (a key of :data:`~mlb_nav_env.viewer.state.PLANNERS`)."""

    key: str


@dataclass(frozen=True)
class SetPlanners:
    """Choose exactly these planners."""

    keys: tuple[str, ...]


@dataclass(frozen=True)
class ToggleView:
    """Switch between the map and the costmap view."""


@dataclass(frozen=True)
class SetView:
    """Show ``"map"`` or ``"costmap"``."""

    view: str


@dataclass(frozen=True)
class Plan:
    """Run every chosen planner from the start to the goal."""


@dataclass(frozen=True)
class Clear:
    """Forget the start, the goal and the results."""


@dataclass(frozen=True)
class Screenshot:
    """Save the current frame as a PNG (``path`` None: a time-stamped name)."""

    path: str | None = None


@dataclass(frozen=True)
class LoadMap:
    """Load a ROS map_server map (YAML)."""

    path: str


@dataclass(frozen=True)
class LoadLayout:
    """Load a generated warehouse layout by name (``warehouses.generate``)."""

    name: str


@dataclass(frozen=True)
class Quit:
    """End the session."""


Event = (
    PointerDown | PointerUp | PointerMove | KeyPress | ClickCell | ClickWorld | HoverCell
    | HoverWorld | SetRadius | TogglePlanner | SetPlanners | ToggleView | SetView | Plan
    | Clear | Screenshot | LoadMap | LoadLayout | Quit
)


def _pair(line: int, key: str, value: object, kind: type) -> tuple:
    if not (isinstance(value, list) and len(value) == 2
            and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)):
        raise ValueError(f"script line {line}: {key!r} needs a pair of numbers, got {value!r}")
    if kind is int and not all(float(v).is_integer() for v in value):
        raise ValueError(f"script line {line}: {key!r} needs integer cells, got {value!r}")
    return (kind(value[0]), kind(value[1]))


def _resolve(base: Path | None, path: str) -> str:
    p = Path(os.path.expanduser(path))
    return str(p if p.is_absolute() or base is None else base / p)


def _event(line: int, obj: object, base: Path | None) -> list[Event]:
    if not isinstance(obj, dict) or len(obj) != 1:
        raise ValueError(f"script line {line}: expected an object with one key, got {obj!r}")
    ((key, value),) = obj.items()
    if key == "click":
        return [ClickWorld(*_pair(line, key, value, float))]
    if key == "click_cell":
        return [ClickCell(*_pair(line, key, value, int))]
    if key == "hover":
        return [HoverWorld(*_pair(line, key, value, float))]
    if key == "hover_cell":
        return [HoverCell(*_pair(line, key, value, int))]
    if key == "press":
        x, y = _pair(line, key, value, int)
        return [PointerMove(x, y), PointerDown(x, y), PointerUp(x, y)]
    if key == "key" and isinstance(value, str) and value:
        return [KeyPress(value, value if len(value) == 1 else "")]
    if key == "radius" and isinstance(value, int) and not isinstance(value, bool):
        return [SetRadius(value)]
    if key == "planners" and isinstance(value, list) and all(isinstance(v, str) for v in value):
        return [SetPlanners(tuple(value))]
    if key == "view" and value in ("map", "costmap"):
        return [SetView(str(value))]
    if key == "plan" and value is True:
        return [Plan()]
    if key == "clear" and value is True:
        return [Clear()]
    if key == "load" and isinstance(value, str):
        return [LoadMap(_resolve(base, value))]
    if key == "layout" and isinstance(value, str):
        return [LoadLayout(value)]
    if key == "screenshot" and isinstance(value, str):
        return [Screenshot(_resolve(base, value))]
    if key == "quit" and value is True:
        return [Quit()]
    raise ValueError(f"script line {line}: cannot read {obj!r} (see mlb_nav_env.viewer.events)")


def parse_script(text: str, base: str | os.PathLike[str] | None = None) -> list[Event]:
    """Read a script (JSON lines, see the module docstring) into events.

    ``base``: the folder that relative paths (``load``, ``screenshot``) are read against.
    """
    base_dir = None if base is None else Path(base)
    events: list[Event] = []
    for n, raw in enumerate(text.splitlines(), start=1):
        s = raw.strip()
        if not s or s.startswith("#"):
            continue
        try:
            obj = json.loads(s)
        except json.JSONDecodeError as e:
            raise ValueError(f"script line {n}: not JSON ({e.msg}): {s!r}") from None
        events.extend(_event(n, obj, base_dir))
    return events


def load_script(path: str | os.PathLike[str]) -> list[Event]:
    """Read a script file; relative paths in it are read against the file's folder."""
    p = Path(path)
    return parse_script(p.read_text(encoding="utf-8"), base=p.parent)
