"""A small window and text API over pygame for numpy-drawn frames (used by the viewer).

numpy draws the pixels of a frame; this module adds the text (:class:`Label`), shows the
result in a window and turns pygame's input into plain tuples, so that code above it never
needs pygame. Off-screen (``visible=False``) it composes frames without opening a display.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from ._pygame import blit_rgb, import_pygame, rgb_surface, surface_rgb

__all__ = ["Label", "Window"]

RGB = tuple[int, int, int]
#: What :meth:`Window.poll` returns: ``("down", x, y)``, ``("up", x, y)`` [px],
#: ``("move", x, y, held)`` (held: the left button is down), ``("key", name, text)``
#: (pygame's key name, e.g. ``"p"``, ``"return"``, ``"["``, and the typed character), and
#: ``("quit",)``.
InputTuple = tuple[Any, ...]


@dataclass(frozen=True)
class Label:
    """A line of text to draw on a frame.

    Parameters
    ----------
    text : str
    pos : tuple of int
        (x, y) [px] of the anchor: the top-left corner, top-right (``anchor="right"``) or
        top-centre (``anchor="center"``) of the text.
    colour : tuple of int
        RGB.
    size : int
        Font size [px] of pygame's default font.
    anchor : {"left", "right", "center"}
    bold : bool
    """

    text: str
    pos: tuple[int, int]
    colour: RGB = (20, 20, 20)
    size: int = 18
    anchor: Literal["left", "right", "center"] = "left"
    bold: bool = False


class Window:
    """Shows numpy frames with text labels; a window, or off-screen with ``visible=False``.

    Parameters
    ----------
    size : tuple of int
        (width, height) [px].
    caption : str
        Window title.
    visible : bool
        Open a display window (under SDL's dummy video driver when headless). False composes
        frames off-screen only (``frame``) and never initialises the display.
    """

    def __init__(self, size: tuple[int, int], caption: str = "", *, visible: bool = True) -> None:
        self.size = (int(size[0]), int(size[1]))
        self.caption = caption
        self.visible = bool(visible)
        self._pg: Any = None
        self._canvas: Any = None
        self._display: Any = None
        self._fonts: dict[tuple[int, bool], Any] = {}
        self._texts: dict[tuple[str, int, bool, RGB], Any] = {}

    def _pygame(self) -> Any:
        if self._pg is None:
            self._pg = import_pygame()
        if self._canvas is None or self._canvas.get_size() != self.size:
            self._canvas = rgb_surface(self.size)
        if self.visible and self._display is None:
            self._pg.display.init()
            self._display = self._pg.display.set_mode(self.size)
            self._pg.display.set_caption(self.caption)
            self._pg.key.set_repeat(300, 40)
        return self._pg

    def resize(self, size: tuple[int, int]) -> None:
        """Change the frame size [px] (the window follows)."""
        self.size = (int(size[0]), int(size[1]))
        if self._display is not None:
            self._display = self._pg.display.set_mode(self.size)

    # -- text ----------------------------------------------------------------------------
    def _rendered(self, label: Label) -> Any:
        key = (label.text, label.size, label.bold, label.colour)
        surf = self._texts.get(key)
        if surf is None:
            font = self._fonts.get((label.size, label.bold))
            if font is None:
                font = self._pg.font.Font(None, label.size)
                font.set_bold(label.bold)
                self._fonts[(label.size, label.bold)] = font
            surf = font.render(label.text, True, label.colour)
            if len(self._texts) > 4000:  # hover readouts make new strings all the time
                self._texts.clear()
            self._texts[key] = surf
        return surf

    def compose(self, rgb: NDArray[np.uint8], labels: list[Label] | tuple[Label, ...] = ()) -> Any:
        """Draw the pixels and the labels onto the canvas surface and return it."""
        self._pygame()
        if rgb.shape[:2] != (self.size[1], self.size[0]):
            raise ValueError(f"frame of shape {rgb.shape} does not fit the {self.size} window")
        blit_rgb(self._canvas, rgb)
        for label in labels:
            surf = self._rendered(label)
            x, y = label.pos
            if label.anchor == "right":
                x -= surf.get_width()
            elif label.anchor == "center":
                x -= surf.get_width() // 2
            self._canvas.blit(surf, (x, y))
        return self._canvas

    def frame(self, rgb: NDArray[np.uint8], labels: list[Label] | tuple[Label, ...] = ()
              ) -> NDArray[np.uint8]:
        """The composed frame as a new (H, W, 3) uint8 RGB array."""
        return surface_rgb(self.compose(rgb, labels))

    def show(self, rgb: NDArray[np.uint8], labels: list[Label] | tuple[Label, ...] = ()) -> None:
        """Compose the frame and put it on the screen (a no-op display when not visible)."""
        canvas = self.compose(rgb, labels)
        if self._display is not None:
            self._display.blit(canvas, (0, 0))
            self._pg.display.flip()

    # -- input ---------------------------------------------------------------------------
    def poll(self, timeout_ms: int = 0) -> list[InputTuple]:
        """Input since the last call (waits up to ``timeout_ms`` for the first one)."""
        pg = self._pygame()
        if self._display is None:
            return []
        events = pg.event.get()
        if not events and timeout_ms > 0:
            first = pg.event.wait(timeout_ms)
            events = [first, *pg.event.get()] if first.type != pg.NOEVENT else []
        out: list[InputTuple] = []
        for e in events:
            if e.type == pg.QUIT:
                out.append(("quit",))
            elif e.type == pg.MOUSEBUTTONDOWN and e.button == 1:
                out.append(("down", *e.pos))
            elif e.type == pg.MOUSEBUTTONUP and e.button == 1:
                out.append(("up", *e.pos))
            elif e.type == pg.MOUSEMOTION:
                out.append(("move", *e.pos, bool(e.buttons[0])))
            elif e.type == pg.KEYDOWN:
                out.append(("key", pg.key.name(e.key), e.unicode))
        return out

    def close(self) -> None:
        """Close the window, if any. Safe to call more than once."""
        if self._display is not None:
            self._pg.display.quit()
        self._display = None
