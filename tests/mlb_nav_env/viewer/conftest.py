"""Fixtures of the viewer's tests. pygame runs headless (dummy video and audio)."""

from __future__ import annotations

import os

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")

import pytest

from mlb_nav_env.viewer import MapSource


@pytest.fixture(scope="session")
def open_source():
    """The "open" layout (20 m x 15 m) at 0.05 m/cell: 300 x 400 cells, 2 px per cell."""
    return MapSource.from_layout("open", resolution=0.05)
