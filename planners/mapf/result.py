"""The frozen result of :func:`planners.mapf.solve` and the scores of a set of paths."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

__all__ = ["MAPFResult", "arrival_times"]


def arrival_times(paths: NDArray[np.int64], goals: NDArray[np.int64]) -> NDArray[np.int64]:
    """Each agent's cost: the first time from which it stays on its goal to the end.

    ``paths`` is ``(N, T, 2)``; an agent that never leaves its goal costs 0.
    """
    n, t = paths.shape[:2]
    if t == 0:
        return np.zeros(n, dtype=np.int64)
    off = (paths != goals[:, None, :]).any(axis=2)  # (N, T): not on its goal at t
    last_off = t - 1 - np.argmax(off[:, ::-1], axis=1)
    return np.where(off.any(axis=1), last_off + 1, 0).astype(np.int64)


@dataclass(frozen=True, eq=False)
class MAPFResult:
    """What a MAPF solver found.

    Attributes
    ----------
    paths : ndarray of int64, shape (N, T, 2)
        Cell ``(row, col)`` of every agent at every time step ``0 .. T-1``; an agent that
        has arrived is padded with its goal. ``T = makespan + 1``. Empty ``(N, 0, 2)``
        when not solved.
    solved : bool
        False when the solver stopped (time limit, or an incomplete solver got stuck)
        without a solution.
    sum_of_costs : int
        Sum of the agents' arrival times (the last time each reaches its goal and stays);
        -1 when not solved.
    makespan : int
        The largest arrival time; -1 when not solved.
    lower_bound : int
        Sum of each agent's own shortest distance (a lower bound of ``sum_of_costs``).
    seconds : float
        Wall time of the search [s], excluding input checks and distance tables.
    solver : str
        The solver's registry name.
    seed : int or None
        The seed the solver's random tie-breaking used (None when it used none).
    history : tuple of (float, int)
        Anytime solvers: ``(seconds, sum_of_costs)`` of each improving solution found,
        in order (the cost-against-time curve); the single solution for the others.
    info : dict
        The solver's counters and its stop reason (``"stop"``: ``"solved"``,
        ``"time limit"``, ``"no solution exists"``, ...).
    """

    paths: NDArray[np.int64]
    solved: bool
    sum_of_costs: int
    makespan: int
    lower_bound: int
    seconds: float
    solver: str
    seed: int | None
    history: tuple[tuple[float, int], ...] = ()
    info: dict[str, object] = field(default_factory=dict)

    @property
    def n_agents(self) -> int:
        return int(self.paths.shape[0])

    @property
    def suboptimality_bound(self) -> float:
        """``sum_of_costs / lower_bound`` (an upper bound of the true suboptimality);
        nan when not solved, 1.0 when every agent starts on its goal."""
        if not self.solved:
            return float("nan")
        return self.sum_of_costs / self.lower_bound if self.lower_bound else 1.0
