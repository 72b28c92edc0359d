"""The ``cbs`` solver: conflict-based search (Sharon et al., AIJ 2015), optimal.

The high level is a best-first search over constraint sets ordered by sum of costs
(ties: fewer constraints, then first made); the low level is space-time A* under an
agent's constraints. Exponential in the number of conflicts: meant for small instances
and as the tests' oracle.
"""

from __future__ import annotations

import heapq
import itertools
import time
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ._kernels.stastar import constrained_path
from .problem import Problem
from .solvers import Outcome, SolverSpec, register_solver

__all__ = ["CBS", "first_conflict"]

_NONE = np.zeros(0, np.int64)


@dataclass(frozen=True)
class _Constraints:
    """One agent's constraints: vertex (v, t) and edge (u, v, t) sets."""

    vertex: frozenset[tuple[int, int]] = frozenset()
    edge: frozenset[tuple[int, int, int]] = frozenset()

    def arrays(self):
        if self.vertex:
            cv, ct = (np.array(x, np.int64) for x in zip(*sorted(self.vertex), strict=True))
        else:
            cv = ct = _NONE
        if self.edge:
            eu, ev, et = (np.array(x, np.int64) for x in zip(*sorted(self.edge), strict=True))
        else:
            eu = ev = et = _NONE
        return cv, ct, eu, ev, et


def _padded(paths: list[NDArray[np.int32]]) -> NDArray[np.int64]:
    t = max(len(p) for p in paths)
    return np.stack([np.concatenate([p, np.full(t - len(p), p[-1], p.dtype)]) for p in paths]
                    ).astype(np.int64)


def first_conflict(configs: NDArray[np.int64]):
    """The earliest conflict of ``(N, T)`` vertex paths: ``("vertex", a, b, v, t)``,
    ``("edge", a, b, u, v, t)`` (a moves u -> v while b moves v -> u, from t) or None."""
    horizon = configs.shape[1]
    for t in range(horizon):
        at = configs[:, t]
        order = np.argsort(at, kind="stable")
        same = np.nonzero(at[order][1:] == at[order][:-1])[0]
        if same.size:
            a, b = int(order[same[0]]), int(order[same[0] + 1])
            return ("vertex", a, b, int(at[a]), t)
        if t + 1 < horizon:
            nxt = configs[:, t + 1]
            moving = np.nonzero(nxt != at)[0]
            if moving.size > 1:
                where = {int(at[i]): int(i) for i in moving}
                for a in moving.tolist():
                    b = where.get(int(nxt[a]))
                    if b is not None and nxt[b] == at[a]:
                        return ("edge", a, b, int(at[a]), int(nxt[a]), t)
    return None


def _run(problem: Problem, time_limit: float, rng) -> Outcome:
    deadline = time.perf_counter() + float(time_limit)
    g = problem.graph
    n = problem.n_agents

    def plan(i: int, c: _Constraints):
        path, status = constrained_path(g.nbr, g.deg, problem.dist[i],
                                        np.int64(problem.start_v[i]),
                                        np.int64(problem.goal_v[i]), *c.arrays(), deadline)
        return path, int(status)

    cons = [_Constraints() for _ in range(n)]
    paths = []
    for i in range(n):
        p, st = plan(i, cons[i])
        if st != 0:
            return Outcome(np.zeros((0, n), np.int32), False,
                           info={"stop": "time limit" if st == 1 else "no path"})
        paths.append(p)
    tie = itertools.count()
    soc = sum(len(p) - 1 for p in paths)
    heap = [(soc, 0, next(tie), cons, paths)]
    expanded = 0
    while heap:
        if time.perf_counter() > deadline:
            return Outcome(np.zeros((0, n), np.int32), False,
                           info={"stop": "time limit", "expanded": expanded})
        soc, depth, _, cons, paths = heapq.heappop(heap)
        expanded += 1
        conflict = first_conflict(_padded(paths))
        if conflict is None:
            return Outcome(_padded(paths).T.astype(np.int32).copy(), True,
                           info={"stop": "solved, optimal", "expanded": expanded})
        if conflict[0] == "vertex":
            _, a, b, v, t = conflict
            branches = [(a, ("v", (v, t))), (b, ("v", (v, t)))]
        else:
            _, a, b, u, v, t = conflict
            branches = [(a, ("e", (u, v, t))), (b, ("e", (v, u, t)))]
        for agent, (kind, item) in branches:
            old = cons[agent]
            new = (_Constraints(old.vertex | {item}, old.edge) if kind == "v"
                   else _Constraints(old.vertex, old.edge | {item}))
            p, st = plan(agent, new)
            if st == 1:
                return Outcome(np.zeros((0, n), np.int32), False,
                               info={"stop": "time limit", "expanded": expanded})
            if st != 0:
                continue
            c2 = list(cons)
            c2[agent] = new
            p2 = list(paths)
            p2[agent] = p
            heapq.heappush(heap, (soc - (len(paths[agent]) - 1) + (len(p) - 1), depth + 1,
                                  next(tie), c2, p2))
    return Outcome(np.zeros((0, n), np.int32), False, info={"stop": "no solution exists"})


CBS = register_solver(SolverSpec(
    name="cbs", run=_run, complete=True, optimal=True, anytime=False, randomized=False,
    description="conflict-based search (Sharon et al. 2015): optimal sum of costs; "
                "exponential, for small instances",
))
