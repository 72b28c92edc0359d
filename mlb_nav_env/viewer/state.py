"""The viewer's model: the map, its costmap, the chosen planners, start and goal, results.

It knows nothing of pygame. :class:`Viewer` takes events (:mod:`.events`) and keeps a
frozen :class:`ViewerState`; slow work (rebuilding the costmap and the landmark tables,
planning) runs as a *job*, a generator that reports its progress between steps so that
the window can redraw a progress bar (:meth:`Viewer.step`).
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from planners import INSCRIBED, Costmap, NoPathError, PlanningError, cost_name

from . import events as ev
from .layout import BUTTONS, ScreenLayout
from .results import Panel, PlannerRun, results_panel
from .sources import PLANNERS, MapSource

_BY_KEY = {p.key: p for p in PLANNERS}

__all__ = ["KEYS", "Viewer", "ViewerState"]

#: The thesis GUI's inflation slider [cells].
RADIUS_RANGE = (0, 20)


#: Keys and what they do, as listed on screen.
KEYS: tuple[tuple[str, str], ...] = (
    ("click", "start, then goal"),
    ("P / Enter", "plan"),
    ("C", "clear"),
    ("V / Tab", "map / costmap"),
    ("[ ]", "inflation -/+"),
    ("1-5", "planners"),
    ("S", "screenshot"),
    ("L", "load map"),
    ("Q / Esc", "quit"),
)


@dataclass(frozen=True)
class ViewerState:
    """Everything the screen shows. Cells are (row, col); ``progress`` is (fraction, what)."""

    source: MapSource
    costmap: Costmap
    radius: int  # [cells]
    chosen: tuple[str, ...]
    start: tuple[int, int] | None = None
    goal: tuple[int, int] | None = None
    runs: tuple[PlannerRun, ...] = ()
    panel: Panel = field(default_factory=lambda: Panel((), None))
    view: str = "map"  # or "costmap"
    hover: tuple[int, int] | None = None
    message: str = ""
    error: bool = False
    progress: tuple[float, str] | None = None
    slider_drag: int | None = None
    prompt: str | None = None  # the map path being typed after "L"
    screenshots: tuple[str | None, ...] = ()  # requested, not yet saved
    running: bool = True

    def __repr__(self) -> str:
        return (f"ViewerState({self.source.name!r} {self.costmap.shape}, radius={self.radius}, "
                f"chosen={self.chosen}, start={self.start}, goal={self.goal}, "
                f"runs={len(self.runs)}, view={self.view!r}, message={self.message!r})")


def _passable(cm: Costmap, cell: tuple[int, int]) -> bool:
    return int(cm.costs[cell]) < INSCRIBED


class Viewer:
    """The planner viewer's model: ``handle`` events, run jobs, read ``state``.

    Parameters
    ----------
    source : MapSource
    radius : int
        Inflation radius [cells], 0..20 (default 5, the thesis's).
    chosen : sequence of str
        Planner keys (default all of :data:`PLANNERS`).

    Examples
    --------
    >>> v = Viewer(MapSource.from_layout("open", resolution=0.1))
    >>> v.handle(ev.ClickWorld(1.0, 1.0)); v.state.start
    (10, 10)
    """

    def __init__(self, source: MapSource, *, radius: int = 5,
                 chosen: tuple[str, ...] | list[str] | None = None) -> None:
        keys = tuple(p.key for p in PLANNERS) if chosen is None else tuple(chosen)
        self._check_keys(keys)
        r = self._check_radius(radius)
        self.state = ViewerState(source, source.costmap(r), r, keys)
        self.layout = ScreenLayout.for_map(source.shape)
        self._job: Iterator[tuple[float, str]] | None = None
        self._warm: set[str] = set()
        self._start_job(self._landmark_steps(), "Map loaded")

    # -- validation ------------------------------------------------------------------------
    @staticmethod
    def _check_keys(keys: tuple[str, ...]) -> None:
        bad = [k for k in keys if k not in _BY_KEY]
        if bad:
            raise ValueError(f"unknown planner(s) {bad}; choose from {list(_BY_KEY)}")

    @staticmethod
    def _check_radius(radius: int) -> int:
        lo, hi = RADIUS_RANGE
        if isinstance(radius, bool) or not isinstance(radius, (int, np.integer)) \
                or not lo <= radius <= hi:
            raise ValueError(f"inflation radius must be an int in {lo}..{hi} cells, "
                             f"got {radius!r}")
        return int(radius)

    # -- jobs ------------------------------------------------------------------------------
    @property
    def busy(self) -> bool:
        """A job (rebuild or plan) is under way."""
        return self._job is not None

    def step(self) -> bool:
        """Run the job to its next progress report; False when it has finished."""
        if self._job is None:
            return False
        try:
            fraction, what = next(self._job)
        except StopIteration:
            self._job = None
            self._set(progress=None)
            return False
        self._set(progress=(fraction, what))
        return True

    def finish(self) -> None:
        """Run the job, if any, to its end."""
        while self.step():
            pass

    def _start_job(self, steps: Iterator[tuple[float, str]], done: str = "") -> None:
        self.finish()

        def job() -> Iterator[tuple[float, str]]:
            yield from steps
            if done:
                self._say(done)

        self._job = job()

    def _landmark_steps(self) -> Iterator[tuple[float, str]]:
        """Build (and let the planners cache) the landmark tables the chosen planners need."""
        cm = self.state.costmap
        todo = [p for p in PLANNERS if p.key in self.state.chosen and p.uses_landmarks
                and p.key not in self._warm]
        free = np.flatnonzero(cm.costs.ravel() < INSCRIBED)
        if not todo or free.size == 0:
            return
        cell = divmod(int(free[0]), cm.shape[1])
        for i, p in enumerate(todo):
            yield (i / len(todo), f"Building landmark tables for {p.label}")
            p.run(cm, cell, cell)  # the tables are cached on this costmap
            self._warm.add(p.key)

    def _rebuild_steps(self, radius: int) -> Iterator[tuple[float, str]]:
        yield (0.0, f"Inflating the costmap: radius {radius} cells")
        cm = self.state.source.costmap(radius)
        self._warm.clear()
        s = self.state
        start = s.start if s.start is not None and _passable(cm, s.start) else None
        goal = s.goal if start is not None and s.goal is not None and _passable(cm, s.goal) \
            else None
        self._set(costmap=cm, radius=radius, start=start, goal=goal, runs=(),
                  panel=results_panel(()))
        yield from self._landmark_steps()

    def _plan_steps(self) -> Iterator[tuple[float, str]]:
        s = self.state
        assert s.start is not None and s.goal is not None
        yield from self._landmark_steps()
        chosen = [p for p in PLANNERS if p.key in s.chosen]
        runs = []
        for i, p in enumerate(chosen):
            yield (i / len(chosen), f"Planning with {p.label}")
            try:
                runs.append(PlannerRun(p.key, p.label, p.run(s.costmap, s.start, s.goal)))
            except (NoPathError, PlanningError) as e:
                runs.append(PlannerRun(p.key, p.label, error=str(e)))
        panel = results_panel(tuple(runs))
        self._set(runs=tuple(runs), panel=panel)
        if panel.recommended is None:
            self._say("No planner found a path", error=True)
        else:
            self._say(f"Planned with {len(runs)} planner(s); recommended: "
                      f"{_BY_KEY[panel.recommended].label}")

    # -- state changes ---------------------------------------------------------------------
    def _set(self, **changes: Any) -> None:
        self.state = replace(self.state, **changes)

    def _say(self, message: str, *, error: bool = False) -> None:
        self._set(message=message, error=error)

    def describe(self, cell: tuple[int, int]) -> str:
        """``cell (r, c) at x = .. m, y = .. m, cost v (kind)``."""
        cm = self.state.costmap
        x, y = cm.cell_to_world(cell)
        v = int(cm.costs[cell])
        return f"cell ({cell[0]}, {cell[1]}) at x = {x:.2f} m, y = {y:.2f} m, " \
               f"cost {v} ({cost_name(v)})"

    def saved(self, path: str, error: str | None = None) -> None:
        """Tell the viewer that the oldest requested screenshot was saved to ``path``
        (or why not)."""
        self._set(screenshots=self.state.screenshots[1:])
        if error is None:
            self._say(f"Saved {path}")
        else:
            self._say(f"Could not save {path}: {error}", error=True)

    # -- events ----------------------------------------------------------------------------
    def handle(self, event: ev.Event) -> None:
        """React to one event. A job it starts runs on :meth:`step` (or ``finish``)."""
        method = getattr(self, "_on_" + type(event).__name__, None)
        if method is None:
            raise TypeError(f"not a viewer event: {event!r}")
        method(event)

    def _on_ClickWorld(self, e: ev.ClickWorld) -> None:
        r, c = (int(v) for v in self.state.costmap.world_to_cell((e.x, e.y)))
        self._on_ClickCell(ev.ClickCell(r, c))

    def _on_ClickCell(self, e: ev.ClickCell) -> None:
        s = self.state
        cell = (int(e.row), int(e.col))
        which = "start" if s.start is None or s.goal is not None else "goal"
        if not s.costmap.in_bounds(cell):
            h, w = s.costmap.shape
            self._say(f"Refused: cell {cell} is outside the {h} x {w} map", error=True)
            return
        if not _passable(s.costmap, cell):
            self._say(f"Refused {which}: {self.describe(cell)} is impassable "
                      f"(cost >= {INSCRIBED})", error=True)
            return
        if which == "start":
            self._set(start=cell, goal=None, runs=(), panel=results_panel(()))
            self._say(f"Start: {self.describe(cell)}. Now click the goal.")
        else:
            self._set(goal=cell)
            self._say(f"Goal: {self.describe(cell)}. Press P to plan.")

    def _on_HoverWorld(self, e: ev.HoverWorld) -> None:
        r, c = (int(v) for v in self.state.costmap.world_to_cell((e.x, e.y)))
        self._on_HoverCell(ev.HoverCell(r, c))

    def _on_HoverCell(self, e: ev.HoverCell) -> None:
        cell = (int(e.row), int(e.col))
        self._set(hover=cell if self.state.costmap.in_bounds(cell) else None)

    def _on_SetRadius(self, e: ev.SetRadius) -> None:
        try:
            r = self._check_radius(e.radius)
        except ValueError as err:
            self._say(str(err), error=True)
            return
        if r != self.state.radius:
            self._start_job(self._rebuild_steps(r), f"Inflation radius: {r} cells")

    def _on_TogglePlanner(self, e: ev.TogglePlanner) -> None:
        self._check_keys((e.key,))
        chosen = self.state.chosen
        keys = tuple(k for k in chosen if k != e.key) if e.key in chosen else (*chosen, e.key)
        self._on_SetPlanners(ev.SetPlanners(keys))

    def _on_SetPlanners(self, e: ev.SetPlanners) -> None:
        self._check_keys(e.keys)
        self._set(chosen=tuple(p.key for p in PLANNERS if p.key in e.keys))

    def _on_ToggleView(self, e: ev.ToggleView) -> None:
        self._set(view="costmap" if self.state.view == "map" else "map")

    def _on_SetView(self, e: ev.SetView) -> None:
        if e.view not in ("map", "costmap"):
            raise ValueError(f"view must be 'map' or 'costmap', got {e.view!r}")
        self._set(view=e.view)

    def _on_Plan(self, e: ev.Plan) -> None:
        s = self.state
        if s.start is None or s.goal is None:
            self._say("Click a start and a goal first", error=True)
        elif not s.chosen:
            self._say("Tick at least one planner first", error=True)
        else:
            self._start_job(self._plan_steps())

    def _on_Clear(self, e: ev.Clear) -> None:
        self._set(start=None, goal=None, runs=(), panel=results_panel(()))
        self._say("Cleared. Click a start.")

    def _on_Screenshot(self, e: ev.Screenshot) -> None:
        self._set(screenshots=(*self.state.screenshots, e.path))

    def _load(self, make: Any, what: str) -> None:
        try:
            source = make()
        except (ValueError, OSError) as err:
            self._say(f"Could not load {what}: {err}", error=True)
            return
        self.finish()
        self._warm.clear()
        s = self.state
        self.state = ViewerState(source, source.costmap(s.radius), s.radius, s.chosen,
                                 view=s.view)
        self.layout = ScreenLayout.for_map(source.shape)
        h, w = source.shape
        self._start_job(self._landmark_steps(),
                        f"Loaded {source.name}: {h} x {w} cells at {source.resolution:g} m/cell")

    def _on_LoadMap(self, e: ev.LoadMap) -> None:
        self._load(lambda: MapSource.from_yaml(e.path), e.path)

    def _on_LoadLayout(self, e: ev.LoadLayout) -> None:
        res = self.state.source.resolution
        self._load(lambda: MapSource.from_layout(e.name, resolution=res), f"layout {e.name!r}")

    def _on_Quit(self, e: ev.Quit) -> None:
        self._set(running=False)

    # -- screen events ---------------------------------------------------------------------
    def _on_PointerMove(self, e: ev.PointerMove) -> None:
        if self.state.slider_drag is not None:
            if e.held:
                self._set(slider_drag=self.layout.slider_value(e.x))
                return
            self._on_PointerUp(ev.PointerUp(e.x, e.y))
        cell = self.layout.cell_at(e.x, e.y)
        self._set(hover=cell)

    def _on_PointerDown(self, e: ev.PointerDown) -> None:
        hit = self.layout.hit(e.x, e.y)
        if hit == "map":
            cell = self.layout.cell_at(e.x, e.y)
            assert cell is not None
            self._on_ClickCell(ev.ClickCell(*cell))
        elif hit == "slider":
            self._set(slider_drag=self.layout.slider_value(e.x))
        elif hit is not None and hit.startswith("planner:"):
            self._on_TogglePlanner(ev.TogglePlanner(PLANNERS[int(hit.split(":")[1])].key))
        elif hit is not None and hit.startswith("button:"):
            name = hit.split(":")[1]
            assert name in BUTTONS
            if name == "load":
                self._on_KeyPress(ev.KeyPress("l"))
            else:
                self.handle({"plan": ev.Plan(), "clear": ev.Clear(), "view": ev.ToggleView(),
                             "save": ev.Screenshot()}[name])

    def _on_PointerUp(self, e: ev.PointerUp) -> None:
        drag = self.state.slider_drag
        if drag is not None:
            self._set(slider_drag=None)
            self._on_SetRadius(ev.SetRadius(drag))

    def _on_KeyPress(self, e: ev.KeyPress) -> None:
        if self.state.prompt is not None:
            self._prompt_key(e)
            return
        k = e.key.lower()
        r = self.state.radius
        lo, hi = RADIUS_RANGE
        if k in ("p", "return", "enter"):
            self._on_Plan(ev.Plan())
        elif k == "c":
            self._on_Clear(ev.Clear())
        elif k in ("v", "tab"):
            self._on_ToggleView(ev.ToggleView())
        elif k in ("[", "-", "left"):
            self._on_SetRadius(ev.SetRadius(max(r - 1, lo)))
        elif k in ("]", "=", "+", "right"):
            self._on_SetRadius(ev.SetRadius(min(r + 1, hi)))
        elif k in ("1", "2", "3", "4", "5"):
            self._on_TogglePlanner(ev.TogglePlanner(PLANNERS[int(k) - 1].key))
        elif k == "s":
            self._on_Screenshot(ev.Screenshot())
        elif k == "l":
            self._set(prompt="")
            self._say("Type the path of a map YAML, then Enter (Esc cancels)")
        elif k in ("q", "escape"):
            self._on_Quit(ev.Quit())

    def _prompt_key(self, e: ev.KeyPress) -> None:
        text = self.state.prompt or ""
        k = e.key.lower()
        if k == "escape":
            self._set(prompt=None)
            self._say("Load cancelled")
        elif k in ("return", "enter"):
            self._set(prompt=None)
            if text.strip():
                self._on_LoadMap(ev.LoadMap(text.strip()))
        elif k == "backspace":
            self._set(prompt=text[:-1])
        elif e.text and e.text.isprintable():
            self._set(prompt=text + e.text)
