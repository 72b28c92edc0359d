"""Fixtures of the fleet env's tests: small fleets on the thesis warehouse."""

from __future__ import annotations

import os

import pytest

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")


@pytest.fixture
def make_fleet():
    """``make_fleet(**kwargs)``: a fleet env (3 robots, 20 s episodes unless told)."""
    from mlb_nav_env import fleet

    def make(**kwargs):
        kwargs.setdefault("robots", 3)
        kwargs.setdefault("time_limit", 20.0)
        return fleet.parallel_env(**kwargs)

    return make
