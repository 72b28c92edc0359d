"""Rendering: the only part of ``mlb_nav_env`` that uses pygame, imported lazily.

- :class:`Renderer` (:mod:`.frames`): the env's frames (``rgb_array`` and ``human``).
- :class:`Window` and :class:`Label` (:mod:`.window`): a window showing numpy-drawn frames
  with text, for the planner viewer (:mod:`mlb_nav_env.viewer`).

Importing this package does not import pygame.
"""

from .frames import COLOURS, Renderer
from .window import Label, Window

__all__ = ["COLOURS", "Label", "Renderer", "Window"]
