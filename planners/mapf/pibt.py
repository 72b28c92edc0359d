"""The ``pibt`` solver: PIBT repeated step by step until every agent rests on its goal."""

from __future__ import annotations

import time

from ._kernels.pibt import pibt_solve
from .problem import Problem
from .solvers import Outcome, SolverSpec, register_solver

__all__ = ["PIBT", "PIBT_SWAP", "max_steps"]

#: The AIJ 2022 PIBT, without LaCAM3's swap operation (``lacam`` uses it).
SWAP = False


def max_steps(problem: Problem) -> int:
    """PIBT's step limit: it can cycle for ever where it is stuck (it is incomplete)."""
    h, w = problem.grid.shape
    return 1000 + 8 * (h + w)


def _runner(swap: bool):
    def run(problem: Problem, time_limit: float, rng) -> Outcome:
        t0 = time.perf_counter()
        g = problem.graph
        status, configs = pibt_solve(g.nbr, g.deg, problem.dist, problem.start_v,
                                     problem.goal_v, max_steps(problem), float(time_limit),
                                     swap, rng)
        solved = status == 0
        reason = {0: "solved", 1: "time limit", 2: "step limit"}[int(status)]
        return Outcome(configs if solved else configs[:0], solved,
                       info={"stop": reason, "steps": int(configs.shape[0] - 1),
                             "kernel_seconds": time.perf_counter() - t0})

    return run


PIBT = register_solver(SolverSpec(
    name="pibt", run=_runner(SWAP), complete=False, optimal=False, anytime=False,
    randomized=True,
    description="PIBT (Okumura et al., AIJ 2022): one greedy step at a time with priority "
                "inheritance and backtracking; fast, incomplete",
))
PIBT_SWAP = register_solver(SolverSpec(
    name="pibt_swap", run=_runner(True), complete=False, optimal=False, anytime=False,
    randomized=True,
    description="PIBT with LaCAM3's swap operation (the configuration generator of "
                "lacam), run on its own; incomplete",
))
