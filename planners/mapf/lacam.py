"""The ``lacam`` and ``lacam_star`` solvers."""

from __future__ import annotations

from ._kernels.lacam import lacam_solve
from .problem import Problem
from .solvers import Outcome, SolverSpec, register_solver

__all__ = ["LACAM", "LACAM_STAR", "MEMORY_BUDGET_BYTES"]

#: Cap on the high-level nodes' memory (each holds a configuration, priorities and an
#: order: 16 bytes per agent); past it the search stops as if out of time.
MEMORY_BUDGET_BYTES = 2 * 1024**3

_STOPS = {0: "solved", 1: "time limit", 2: "no solution exists", 3: "memory budget",
          4: "solved, proven optimal"}


def _runner(anytime: bool):
    def run(problem: Problem, time_limit: float, rng) -> Outcome:
        g = problem.graph
        max_nodes = max(1000, MEMORY_BUDGET_BYTES // (16 * problem.n_agents))
        status, configs, ht, hc, n_high, n_iter = lacam_solve(
            g.nbr, g.deg, problem.dist, problem.start_v, problem.goal_v, float(time_limit),
            anytime, max_nodes, rng,
        )
        solved = configs.shape[0] > 0
        history = tuple((float(t), int(c)) for t, c in zip(ht, hc, strict=True))
        return Outcome(configs, solved, history,
                       info={"stop": _STOPS[int(status)], "high_level_nodes": int(n_high),
                             "iterations": int(n_iter), "proven_optimal": int(status) == 4})

    return run


LACAM = register_solver(SolverSpec(
    name="lacam", run=_runner(False), complete=True, optimal=False, anytime=False,
    randomized=True,
    description="LaCAM (Okumura, AAAI 2023): depth-first search over configurations, "
                "PIBT as the successor generator; complete, stops at the first solution",
))
LACAM_STAR = register_solver(SolverSpec(
    name="lacam_star", run=_runner(True), complete=True, optimal=False, anytime=True,
    randomized=True,
    description="LaCAM* (Okumura, IJCAI 2023): LaCAM that keeps refining until the time "
                "limit; converges to the optimal sum of loss",
))
