"""The ``lacam`` and ``lacam_star`` solvers."""

from __future__ import annotations

import time

from ._kernels.lacam import lacam_solve
from ._kernels.lns import lns_refine
from .problem import Problem
from .solvers import Outcome, SolverSpec, register_solver

__all__ = ["ANYTIME_SHARE", "LACAM", "LACAM_STAR", "MEMORY_BUDGET_BYTES", "REFINE_SUBSET"]

#: Cap on the high-level nodes' memory (each holds a configuration, priorities and an
#: order: 16 bytes per agent); past it the search stops as if out of time.
MEMORY_BUDGET_BYTES = 2 * 1024**3
#: PIBT with the swap operation of LaCAM3 as the configuration generator.
SWAP = True
#: ``lacam_star``: share of the time left after the first solution that the LaCAM*
#: search keeps; the rest goes to the large-neighbourhood refiner (unless the search
#: proved its solution optimal before).
ANYTIME_SHARE = 0.02
#: Agents replanned together by one refinement step.
REFINE_SUBSET = 4
#: Expansion cap of one agent's space-time A* in a refinement step (a step that hits it
#: is dropped: a blocked agent would otherwise search the whole space-time graph).
REFINE_EXPANSIONS = 5_000

_STOPS = {0: "solved", 1: "time limit", 2: "no solution exists", 3: "memory budget",
          4: "solved, proven optimal"}


def _search(problem: Problem, time_limit: float, rng, anytime: bool, share: float):
    g = problem.graph
    max_nodes = max(1000, MEMORY_BUDGET_BYTES // (16 * problem.n_agents))
    return lacam_solve(g.nbr, g.deg, problem.dist, problem.start_v, problem.goal_v,
                       float(time_limit), anytime, share, SWAP, max_nodes, rng)


def _run_lacam(problem: Problem, time_limit: float, rng) -> Outcome:
    status, configs, ht, hc, n_high, n_iter = _search(problem, time_limit, rng, False, 0.0)
    return Outcome(configs, configs.shape[0] > 0,
                   tuple((float(t), int(c)) for t, c in zip(ht, hc, strict=True)),
                   info={"stop": _STOPS[int(status)], "high_level_nodes": int(n_high),
                         "iterations": int(n_iter)})


def _run_lacam_star(problem: Problem, time_limit: float, rng) -> Outcome:
    t0 = time.perf_counter()
    status, configs, ht, hc, n_high, n_iter = _search(problem, time_limit, rng, True,
                                                      ANYTIME_SHARE)
    history = [(float(t), int(c)) for t, c in zip(ht, hc, strict=True)]
    info: dict[str, object] = {"stop": _STOPS[int(status)], "high_level_nodes": int(n_high),
                               "iterations": int(n_iter), "refine_iterations": 0}
    if configs.shape[0] > 0 and int(status) != 4:
        g = problem.graph
        configs, n_ref, n_better, rt, rc = lns_refine(
            g.nbr, g.deg, problem.dist, problem.goal_v, configs, REFINE_SUBSET,
            REFINE_EXPANSIONS,
            t0 + float(time_limit), t0, rng)
        history += [(float(t), int(c)) for t, c in zip(rt, rc, strict=True)]
        info.update(refine_iterations=int(n_ref), refine_improvements=int(n_better))
    return Outcome(configs, configs.shape[0] > 0, tuple(history), info=info)


LACAM = register_solver(SolverSpec(
    name="lacam", run=_run_lacam, complete=True, optimal=False, anytime=False,
    randomized=True,
    description="LaCAM (Okumura, AAAI 2023): depth-first search over configurations, "
                "PIBT with LaCAM3's swap as the successor generator; complete, stops at "
                "the first solution",
))
LACAM_STAR = register_solver(SolverSpec(
    name="lacam_star", run=_run_lacam_star, complete=True, optimal=False, anytime=True,
    randomized=True,
    description="LaCAM* (Okumura, IJCAI 2023): LaCAM that keeps searching after its first "
                "solution (optimal sum of loss in the limit), then refines by replanning "
                "small groups of agents until the time limit",
))
