"""Compile every MAPF kernel once, so that no time limit pays numba's compile time."""

from __future__ import annotations

import time

import numpy as np

from ._kernels.lns import lns_refine
from .problem import make_problem
from .solve import kernel_rng
from .solvers import SOLVERS

__all__ = ["warm_up"]


def warm_up() -> float:
    """Run every registered solver (and the refiner) on a 3 x 3 swap; return the seconds
    it took (about 1 s with numba's on-disk cache, tens of seconds without).

    :func:`planners.mapf.solve` measures its ``time_limit`` from the call, so the first
    call in a process would otherwise spend part of it compiling or loading kernels.
    """
    t0 = time.perf_counter()
    problem = make_problem(np.zeros((3, 3), bool), [(0, 0), (0, 2)], [(0, 2), (0, 0)])
    out = None
    for spec in list(SOLVERS.values()):
        out = spec.run(problem, 60.0, kernel_rng(0))
    g = problem.graph
    configs = np.stack([problem.start_v, problem.start_v[::-1]]).astype(np.int32)
    if out is not None and out.solved:
        configs = out.configs
    lns_refine(g.nbr, g.deg, problem.dist, problem.goal_v, configs, 2, 100,
               time.perf_counter() + 0.01, t0, kernel_rng(0))
    return time.perf_counter() - t0
