"""``solve``: check an instance, run a registered solver, score its paths."""

from __future__ import annotations

import math
import time

import numpy as np
from numpy.typing import ArrayLike

from .errors import MAPFInputError
from .problem import Problem, make_problem
from .result import MAPFResult, arrival_times
from .solvers import Outcome, SolverSpec, get_solver

__all__ = ["kernel_rng", "resolve_seed", "solve", "to_result"]


def resolve_seed(seed: int | np.random.Generator | None) -> int:
    """A non-negative int seed: ``seed`` itself, one drawn from a Generator, or fresh
    entropy for None (so the result still records a seed that reproduces it)."""
    if isinstance(seed, np.random.Generator):
        return int(seed.integers(0, 2**63 - 1))
    if seed is None:
        return int(np.random.default_rng().integers(0, 2**63 - 1))
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise MAPFInputError(f"seed must be a non-negative int, a Generator or None, got {seed!r}")
    return int(seed)


def kernel_rng(seed: int) -> np.ndarray:
    """The kernels' generator state for ``seed`` (splitmix64 of it; never 0)."""
    z = (int(seed) + 0x9E3779B97F4A7C15) & 0xFFFFFFFFFFFFFFFF
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & 0xFFFFFFFFFFFFFFFF
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & 0xFFFFFFFFFFFFFFFF
    z ^= z >> 31
    return np.array([z or 1], dtype=np.uint64)


def to_result(problem: Problem, out: Outcome, spec: SolverSpec, seed: int | None,
              seconds: float) -> MAPFResult:
    """Score an :class:`Outcome` into a :class:`MAPFResult` (paths trimmed to the makespan)."""
    n = problem.n_agents
    if not out.solved or out.configs.shape[0] == 0:
        return MAPFResult(np.zeros((n, 0, 2), np.int64), False, -1, -1, problem.lower_bound,
                          seconds, spec.name, seed, out.history, dict(out.info))
    paths = problem.graph.cells[out.configs].transpose(1, 0, 2).astype(np.int64)
    arrive = arrival_times(paths, problem.goals)
    makespan = int(arrive.max())
    paths = np.ascontiguousarray(paths[:, : makespan + 1])
    soc = int(arrive.sum())
    history = out.history or ((seconds, soc),)
    return MAPFResult(paths, True, soc, makespan, problem.lower_bound, seconds, spec.name,
                      seed, history, dict(out.info))


def solve(
    grid: ArrayLike,
    starts: ArrayLike,
    goals: ArrayLike,
    solver: str | SolverSpec = "lacam",
    *,
    time_limit: float = 10.0,
    seed: int | np.random.Generator | None = 0,
    heuristic: str = "exact",
) -> MAPFResult:
    """Solve a multi-agent path finding instance on a 4-connected grid.

    Each step an agent moves up, down, left or right, or waits (cost 1 each); no two
    agents share a cell at a time or swap cells over a step; an agent's cost is the time
    it last arrives on its goal.

    Parameters
    ----------
    grid : array of bool, shape (H, W)
        True = blocked (the output of :func:`warehouses.read_movingai_map`).
    starts, goals : array of int, shape (N, 2)
        ``(row, col)`` cells, distinct, free, each goal reachable from its start.
    solver : str or SolverSpec
        A name in :data:`planners.mapf.SOLVERS`: ``"pibt"``, ``"lacam"``,
        ``"lacam_star"``, ``"prioritized"`` or ``"cbs"``.
    time_limit : float
        [s] of search; a solver that runs out returns ``solved=False``.
    seed : int, Generator or None
        Seed of the random tie-breaking; the same seed gives the same paths.
    heuristic : str
        ``"exact"`` (one BFS table per goal) or ``"landmarks"`` (ALT lower bounds from
        five landmark BFS; ``lower_bound`` is then their sum, a weaker bound).

    Returns
    -------
    MAPFResult

    Raises
    ------
    MAPFInputError
        Malformed or infeasible input (see :func:`make_problem`), an unknown solver, a bad
        time limit or seed.

    Examples
    --------
    >>> import numpy as np
    >>> from planners import mapf
    >>> grid = np.zeros((3, 3), bool)
    >>> _ = mapf.warm_up()  # compile the kernels first: the time limit counts from the call
    >>> r = mapf.solve(grid, [(0, 0), (0, 2)], [(0, 2), (0, 0)], "cbs")
    >>> r.solved, r.sum_of_costs, r.lower_bound
    (True, 6, 4)
    >>> mapf.validate(grid, [(0, 0), (0, 2)], [(0, 2), (0, 0)], r.paths)
    """
    spec = get_solver(solver)
    if isinstance(time_limit, bool) or not isinstance(time_limit, (int, float)) or not (
        math.isfinite(time_limit) and time_limit > 0
    ):
        raise MAPFInputError(f"time_limit must be a positive number of seconds, got {time_limit!r}")
    seed_used = resolve_seed(seed)
    problem = make_problem(grid, starts, goals, heuristic=heuristic)
    t0 = time.perf_counter()
    out = spec.run(problem, float(time_limit), kernel_rng(seed_used))
    seconds = time.perf_counter() - t0
    return to_result(problem, out, spec, seed_used if spec.randomized else None, seconds)
