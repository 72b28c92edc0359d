"""The planner viewer: the thesis's GUI rebuilt on pygame (``mlb-nav view``).

A pure model (:mod:`.sources`, :mod:`.state`, :mod:`.events`, :mod:`.results`,
:mod:`.layout`) and a numpy frame (:mod:`.drawing`) know nothing of pygame; text and the
window come from :mod:`mlb_nav_env.rendering` (:mod:`.app` puts them together).
:mod:`.command` is ``mlb-nav view``. See docs/viewer.md.
The names below load on first use, so ``mlb-nav --help`` stays fast.

>>> from mlb_nav_env.viewer import ClickWorld, MapSource, Plan, Viewer
>>> v = Viewer(MapSource.from_layout("open", resolution=0.1))
>>> v.handle(ClickWorld(1.0, 1.0)); v.handle(ClickWorld(18.0, 13.0)); v.handle(Plan())
>>> v.finish(); [round(row.length_m, 2) for row in v.state.panel.rows][:4]
[21.97, 21.97, 21.97, 21.97]
"""

from __future__ import annotations

import importlib
from typing import Any

_EXPORTS = {
    "PLANNERS": "sources",
    "MapSource": "sources",
    "Viewer": "state",
    "ViewerState": "state",
    "Grade": "results",
    "Panel": "results",
    "results_panel": "results",
    "ViewerApp": "app",
    "FrameDrawer": "drawing",
    "ScreenLayout": "layout",
    **{name: "events" for name in (
        "Clear", "ClickCell", "ClickWorld", "HoverCell", "HoverWorld", "KeyPress", "LoadLayout",
        "LoadMap", "Plan", "PointerDown", "PointerMove", "PointerUp", "Quit", "Screenshot",
        "SetPlanners", "SetRadius", "SetView", "TogglePlanner", "ToggleView", "load_script",
        "parse_script")},
}

__all__ = [
    "PLANNERS",
    "Clear",
    "ClickCell",
    "ClickWorld",
    "FrameDrawer",
    "Grade",
    "HoverCell",
    "HoverWorld",
    "KeyPress",
    "LoadLayout",
    "LoadMap",
    "MapSource",
    "Panel",
    "Plan",
    "PointerDown",
    "PointerMove",
    "PointerUp",
    "Quit",
    "ScreenLayout",
    "Screenshot",
    "SetPlanners",
    "SetRadius",
    "SetView",
    "TogglePlanner",
    "ToggleView",
    "Viewer",
    "ViewerApp",
    "ViewerState",
    "load_script",
    "parse_script",
    "results_panel",
]
assert sorted(__all__) == sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{module}", __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return __all__
