"""Helpers of the viewer's tests."""

from __future__ import annotations

from pathlib import Path

ROOT = Path(__file__).resolve().parents[3]


def ros_map_yaml() -> Path:
    """A TurtleBot3 map_server map of ../shared/data (CI always has it)."""
    import pytest

    p = ROOT.parent / "shared" / "data" / "ros_maps" / "turtlebot3_world.yaml"
    if not p.is_file():
        pytest.fail(f"shared test data missing: {p}", pytrace=False)
    return p
