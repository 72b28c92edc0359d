"""Exceptions raised by the planners."""

from __future__ import annotations

__all__ = ["CostmapError", "InvalidCellError", "LandmarkError", "NoPathError", "PlanningError"]


class PlanningError(Exception):
    """Base class of every error the planning library raises on purpose."""


class CostmapError(PlanningError, ValueError):
    """A costmap, occupancy grid or cost model is malformed (dtype, shape, values)."""


class InvalidCellError(PlanningError, ValueError):
    """A start or goal cell is out of bounds or on an impassable cell."""


class NoPathError(PlanningError):
    """The goal cannot be reached from the start under the cost model."""


class LandmarkError(PlanningError, ValueError):
    """Landmark tables do not match the costmap or cost model, or a file is corrupt."""
