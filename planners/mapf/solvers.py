"""The solver registry: one frozen :class:`SolverSpec` per MAPF solver.

A solver is a function ``run(problem, time_limit, rng) -> Outcome``; ``rng`` is the
one-element uint64 state of the kernels' random generator. Register your own with
:func:`register_solver` and :func:`planners.mapf.solve` finds it by name.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from .errors import MAPFInputError
from .problem import Problem

__all__ = ["SOLVERS", "Outcome", "SolverSpec", "get_solver", "register_solver"]


@dataclass(frozen=True)
class Outcome:
    """What a solver's ``run`` returns.

    Attributes
    ----------
    configs : ndarray of int32, shape (T, N)
        Vertex of every agent at every time (``T = 0`` when not solved).
    solved : bool
    history : tuple of (float, int)
        ``(seconds, sum_of_costs)`` of improving solutions (anytime solvers).
    info : dict
        Solver-specific counters (nodes, iterations, restarts, the stop reason).
    """

    configs: NDArray[np.int32]
    solved: bool
    history: tuple[tuple[float, int], ...] = ()
    info: dict[str, object] = field(default_factory=dict)


@dataclass(frozen=True)
class SolverSpec:
    """A MAPF solver.

    Attributes
    ----------
    name : str
        Registry key.
    run : callable
        ``run(problem, time_limit, rng) -> Outcome``; ``time_limit`` [s].
    complete : bool
        Finds a solution whenever one exists, given time.
    optimal : bool
        Its first solution minimises the sum of costs.
    anytime : bool
        Uses the whole time limit to improve its solution.
    randomized : bool
        Uses the seed (random tie-breaking).
    description : str
    """

    name: str
    run: Callable[[Problem, float, NDArray[np.uint64]], Outcome]
    complete: bool
    optimal: bool
    anytime: bool
    randomized: bool
    description: str


SOLVERS: dict[str, SolverSpec] = {}


def register_solver(spec: SolverSpec) -> SolverSpec:
    """Add ``spec`` to :data:`SOLVERS` (replacing one of the same name); return it."""
    if not isinstance(spec, SolverSpec):
        raise MAPFInputError(f"expected a SolverSpec, got {type(spec).__name__}")
    SOLVERS[spec.name] = spec
    return spec


def get_solver(solver: str | SolverSpec) -> SolverSpec:
    """The spec of ``solver`` (a registry name or a spec)."""
    if isinstance(solver, SolverSpec):
        return solver
    try:
        return SOLVERS[solver]
    except (KeyError, TypeError):
        raise MAPFInputError(
            f"unknown MAPF solver {solver!r}; known: {', '.join(sorted(SOLVERS))}"
        ) from None
