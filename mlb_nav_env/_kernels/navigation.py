"""Compiled parts of the navigation stack's replanning decision (private; numba only).

:class:`mlb_nav_env.navigation.Navigator` keeps its plan as flat cells with the cost of
the path from each cell to the goal, and asks here whether a cell of the path ahead is
impassable, and whether a cell that opened since the last plan could give a cheaper
path than the rest of the current one (a lower bound through it, from octile distances
and landmark tables of the floor map, below the rest of the plan's cost).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from planners.kernels import landmark_bound, octile

INSCRIBED = 253


@njit(cache=True, nogil=True)
def path_costs(cells, costs, values, ha, beta):  # pragma: no cover - compiled
    """Cost of the path ``cells`` ((N, 2) row, col) from each of its cells to its end,
    under the cost model's edge weight ``step (1 + ha (cu + cv) + beta |cu - cv|)``, the
    cost values ``values[costs[cell]]`` of the uint8 grid ``costs``."""
    n = cells.shape[0]
    out = np.zeros(n)
    for i in range(n - 2, -1, -1):
        dr = abs(cells[i + 1, 0] - cells[i, 0])
        dc = abs(cells[i + 1, 1] - cells[i, 1])
        step = math.sqrt(float(dr * dr + dc * dc))
        cu = values[costs[cells[i, 0], cells[i, 1]]]
        cv = values[costs[cells[i + 1, 0], cells[i + 1, 1]]]
        out[i] = out[i + 1] + step * (1.0 + ha * (cu + cv) + beta * abs(cu - cv))
    return out


@njit(cache=True, nogil=True)
def blocked_between(cells, i0, i1, costs):  # pragma: no cover - compiled
    """True when a cell of ``cells[i0:i1]`` ((N, 2) row, col) costs INSCRIBED or more."""
    for i in range(max(i0, 0), min(i1, cells.shape[0])):
        if costs[cells[i, 0], cells[i, 1]] >= INSCRIBED:
            return True
    return False


@njit(cache=True, nogil=True)
def blocked_ahead(cells, arc_cells, lo, hi, costs):  # pragma: no cover - compiled
    """True when a cell of ``cells`` from the first at arc length >= ``lo`` (but never the
    start cell, which may lie in a band) through the first at >= ``hi`` (``arc_cells``:
    the arc length of each, ascending, as numpy's searchsorted left) is impassable."""
    i0 = np.searchsorted(arc_cells, lo)
    i1 = np.searchsorted(arc_cells, hi)
    return blocked_between(cells, max(i0, 1), i1 + 1, costs)


@njit(cache=True, nogil=True)
def nearest_from(cells, i0, r, c):  # pragma: no cover - compiled
    """Index >= ``i0`` of the cell of ``cells`` ((N, 2) row, col) nearest to (r, c), the
    first of equals (``i0`` clipped to the path)."""
    n = cells.shape[0]
    i0 = min(max(i0, 0), n - 1)
    best = i0
    best_d = -1
    for i in range(i0, n):
        dr = cells[i, 0] - r
        dc = cells[i, 1] - c
        d = dr * dr + dc * dc
        if best_d < 0 or d < best_d:
            best = i
            best_d = d
    return best


@njit(cache=True, nogil=True)
def cheaper_through(cells, n, costs, before, w, robot, goal, table, bound):  # pragma: no cover
    """True when one of the flat cells ``cells[:n]`` is passable in ``costs`` and was not
    in ``before`` (it opened), and a path from ``robot`` to ``goal`` (flat cells) through
    it could cost less than ``bound``: its lower bound, octile distances or the landmark
    bounds of ``table`` ((H W, L); L may be 0) on both legs, is below."""
    t_robot = table[robot]
    t_goal = table[goal]
    for i in range(n):
        q = cells[i]
        if costs[q] >= INSCRIBED or before[q] < INSCRIBED:
            continue
        a = octile(robot, q, w)
        b = octile(q, goal, w)
        if a + b >= bound:
            continue  # the landmark bounds are no lower
        a = max(a, landmark_bound(table, q, t_robot))
        b = max(b, landmark_bound(table, q, t_goal))
        if a + b < bound:
            return True
    return False
