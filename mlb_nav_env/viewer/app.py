"""Running the viewer: a window fed by the mouse and keys, or a script, off-screen."""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable

import numpy as np
from numpy.typing import NDArray

from planners.pictures import save_png

from ..rendering import Window
from . import events as ev
from .drawing import FrameDrawer
from .results import console_table
from .sources import warm_up
from .state import Viewer

__all__ = ["ViewerApp"]


def _from_window(t: tuple) -> ev.Event | None:
    kind = t[0]
    if kind == "quit":
        return ev.Quit()
    if kind == "down":
        return ev.PointerDown(int(t[1]), int(t[2]))
    if kind == "up":
        return ev.PointerUp(int(t[1]), int(t[2]))
    if kind == "move":
        return ev.PointerMove(int(t[1]), int(t[2]), bool(t[3]))
    if kind == "key":
        return ev.KeyPress(str(t[1]), str(t[2]))
    return None


class ViewerApp:
    """A :class:`Viewer` on a :class:`~mlb_nav_env.rendering.Window`.

    Parameters
    ----------
    viewer : Viewer
    visible : bool
        Open a window (False: compose frames off-screen, for scripts and tests).
    console : callable, optional
        Receives the thesis's console table after each plan (e.g. ``print``).
    """

    def __init__(self, viewer: Viewer, *, visible: bool = True,
                 console: Callable[[str], object] | None = None) -> None:
        self.viewer = viewer
        warm_up()  # so the panel's times are query times, not first-call loading
        self.window = Window(viewer.layout.size, "MLB A* planner viewer", visible=visible)
        self.drawer = FrameDrawer()
        self.console = console
        if visible:
            self.redraw()  # the window opens now; the start-up job shows its progress
            self._run_job()
        else:
            self.viewer.finish()

    def frame(self) -> NDArray[np.uint8]:
        """The current frame as an (H, W, 3) uint8 RGB array (what a screenshot saves)."""
        self._fit()
        return self.window.frame(*self.drawer.draw(self.viewer))

    def redraw(self) -> None:
        """Draw the current state into the window."""
        self._fit()
        self.window.show(*self.drawer.draw(self.viewer))

    def _fit(self) -> None:
        if self.window.size != self.viewer.layout.size:
            self.window.resize(self.viewer.layout.size)

    def feed(self, event: ev.Event) -> None:
        """Handle one event, run the job it started (redrawing its progress), save the
        screenshots it asked for."""
        runs = self.viewer.state.runs
        self.viewer.handle(event)
        self._run_job()
        s = self.viewer.state
        if self.console is not None and s.runs and s.runs is not runs:
            self.console(console_table(s.panel))
        for path in s.screenshots:
            name = path or time.strftime("viewer-%Y%m%d-%H%M%S.png")
            try:
                save_png(self.frame(), name)
            except (OSError, ValueError) as e:
                self.viewer.saved(name, error=str(e))
            else:
                self.viewer.saved(name)

    def _run_job(self) -> None:
        while self.viewer.step():
            if self.window.visible:
                self.redraw()
                self.window.poll()  # keep the window alive while the job runs

    def run(self, events: Iterable[ev.Event]) -> None:
        """Feed events (a script) until they end or one quits."""
        for e in events:
            self.feed(e)
            if not self.viewer.state.running:
                break

    def loop(self) -> None:
        """The interactive loop: until the window closes or Q/Esc."""
        if not self.window.visible:
            raise RuntimeError("the interactive loop needs a visible window (visible=True)")
        self.redraw()
        while self.viewer.state.running:
            for t in self.window.poll(timeout_ms=100):
                e = _from_window(t)
                if e is not None:
                    self.feed(e)
            self.redraw()

    def close(self) -> None:
        self.window.close()
