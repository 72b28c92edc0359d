"""Exceptions of the multi-agent path finding package."""

from __future__ import annotations

from ..errors import PlanningError

__all__ = ["ConflictError", "MAPFError", "MAPFInputError"]


class MAPFError(PlanningError):
    """Base class of every error :mod:`planners.mapf` raises on purpose."""


class MAPFInputError(MAPFError, ValueError):
    """A MAPF instance is malformed: shapes, cells out of bounds or blocked, duplicated
    starts or goals, a goal unreachable from its start, an unknown solver, a bad option."""


class ConflictError(MAPFError, ValueError):
    """A set of paths is not a valid MAPF solution; the first violation found.

    Attributes
    ----------
    kind : str
        ``"vertex"``, ``"edge"`` (two agents swap cells), ``"jump"`` (a move to a cell
        that is not a 4-neighbour), ``"blocked"``, ``"start"``, ``"goal"`` (a path
        that does not end on its goal) or ``"shape"``.
    agents : tuple of int
        The agent ids involved (one or two).
    time : int
        The time step of the violation (for an edge conflict or a jump: the step that
        starts at ``time`` and ends at ``time + 1``); -1 when it has no time.
    cell : tuple of int
        The cell ``(row, col)`` where it happens (the first agent's cell at ``time + 1``
        for a swap or a jump); ``(-1, -1)`` when it has none.
    """

    def __init__(
        self,
        message: str,
        *,
        kind: str,
        agents: tuple[int, ...] = (),
        time: int = -1,
        cell: tuple[int, int] = (-1, -1),
    ) -> None:
        super().__init__(message)
        self.kind = kind
        self.agents = agents
        self.time = time
        self.cell = cell
