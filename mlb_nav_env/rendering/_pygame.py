"""pygame, imported lazily, and the few surface helpers every renderer shares."""

from __future__ import annotations

import os
from typing import Any

import numpy as np
from numpy.typing import NDArray

_RGB_MASKS = (0x0000FF, 0x00FF00, 0xFF0000, 0)  # byte order R, G, B in memory


def import_pygame() -> Any:
    """pygame with its font module initialised (never the mixer); no banner on stdout."""
    os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
    import pygame

    if not pygame.font.get_init():
        pygame.font.init()
    return pygame


def rgb_surface(size: tuple[int, int]) -> Any:
    """A 24-bit surface of ``size`` (width, height) [px] whose bytes are R, G, B per pixel."""
    return import_pygame().Surface(size, 0, 24, _RGB_MASKS)


def surface_rgb(surface: Any) -> NDArray[np.uint8]:
    """A new (H, W, 3) uint8 RGB array of a surface made by :func:`rgb_surface`."""
    w, h = surface.get_size()
    buf = np.frombuffer(surface.get_buffer(), dtype=np.uint8).reshape(h, surface.get_pitch())
    return buf[:, : 3 * w].reshape(h, w, 3).copy()


def blit_rgb(surface: Any, rgb: NDArray[np.uint8], at: tuple[int, int] = (0, 0)) -> None:
    """Copy an (H, W, 3) uint8 array onto ``surface`` with its top-left corner at ``at``."""
    pg = import_pygame()
    h, w = rgb.shape[:2]
    img = pg.image.frombuffer(np.ascontiguousarray(rgb, dtype=np.uint8).tobytes(), (w, h), "RGB")
    surface.blit(img, at)
