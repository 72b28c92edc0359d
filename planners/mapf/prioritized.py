"""The ``prioritized`` solver: prioritized planning with space-time A* (the baseline)."""

from __future__ import annotations

import time

import numpy as np

from ._kernels.stastar import prioritized_solve
from .problem import Problem
from .solvers import Outcome, SolverSpec, register_solver

__all__ = ["PRIORITIZED"]


def _run(problem: Problem, time_limit: float, rng) -> Outcome:
    g = problem.graph
    # longest trips first, then random orders after a failure
    d0 = problem.dist[np.arange(problem.n_agents), problem.start_v]
    first = np.argsort(-d0, kind="stable").astype(np.int32)
    deadline = time.perf_counter() + float(time_limit)
    status, configs, restarts = prioritized_solve(g.nbr, g.deg, problem.dist,
                                                  problem.start_v, problem.goal_v, first,
                                                  deadline, rng)
    return Outcome(configs, status == 0,
                   info={"stop": "solved" if status == 0 else "time limit",
                         "restarts": int(restarts)})


PRIORITIZED = register_solver(SolverSpec(
    name="prioritized", run=_run, complete=False, optimal=False, anytime=False,
    randomized=True,
    description="prioritized planning: agents one by one (longest first) by space-time A* "
                "around a reservation table; random restarts on failure; incomplete",
))
