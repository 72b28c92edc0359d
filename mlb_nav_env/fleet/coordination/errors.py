"""The coordination's exception."""

from __future__ import annotations

__all__ = ["CoordinationError"]


class CoordinationError(ValueError):
    """Bad input to the coordination: a malformed map or position, a robot off the coarse
    graph, two robots in one coarse cell, an unreachable goal, an unknown option."""
