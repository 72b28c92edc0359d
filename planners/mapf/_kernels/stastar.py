"""Space-time A* under reservations: the low level of prioritized planning and of CBS.

A state is ``(vertex, time)``; each step moves to a 4-neighbour or waits. Forbidden:
a vertex at a time (key ``t * V + v`` in ``vres``), a move ``u -> v`` starting at ``t``
(key ``(t * V + u) * V + v`` in ``eres``), and a vertex from a time on (``park_from[v]``:
an agent resting on its goal). The search ends on the goal at a time after
``goal_last``, the last time the goal is reserved, so the agent can rest there. Past
``t_static`` (the last time any reservation starts) states that differ only in time
are the same state, which keeps the search finite: it fails when no path exists.

The key is ``f = max(t + h, goal_last + 1)`` (still a consistent lower bound: the agent
cannot rest on its goal before ``goal_last + 1``), ties to the state nearer the goal, so
an agent that must wait for its goal to clear walks there and waits instead of
searching the whole space-time cone below that time.
"""

from __future__ import annotations

import numpy as np
from numba import njit, types
from numba.typed import Dict

from ..._kernels.heap import heap2_pop, heap2_push
from .clock import now, rand_int
from .pools import grow1

BIG = np.int64(1) << np.int64(40)


@njit(cache=True, nogil=True)
def push_node(nodes, heap, n_nodes, n_heap, u, t1, parent, f, tie):  # pragma: no cover
    """Add search node ``(u, t1)`` with ``parent`` and key ``(f, tie)`` to the pools.

    ``nodes = (vertex, time, parent)`` and ``heap = (key1, key2, node)`` arrays, grown as
    needed; returns them with the new sizes.
    """
    nv, nt, npar = nodes
    hk1, hk2, hval = heap
    if n_nodes + 1 > nv.shape[0]:
        nv = grow1(nv, n_nodes + 1)
        nt = grow1(nt, n_nodes + 1)
        npar = grow1(npar, n_nodes + 1)
    nv[n_nodes] = u
    nt[n_nodes] = t1
    npar[n_nodes] = parent
    if n_heap + 1 > hk1.shape[0]:
        hk1 = grow1(hk1, n_heap + 1)
        hk2 = grow1(hk2, n_heap + 1)
        hval = grow1(hval, n_heap + 1)
    n_heap = heap2_push(hk1, hk2, hval, n_heap, f, tie, n_nodes)
    return (nv, nt, npar), (hk1, hk2, hval), n_nodes + 1, n_heap


@njit(cache=True, nogil=True)
def trace(nv, npar, cur, t):  # pragma: no cover - compiled
    """The vertices from the root to node ``cur`` (at time ``t``)."""
    out = np.empty(t + 1, np.int32)
    c = cur
    for k in range(t, -1, -1):
        out[k] = nv[c]
        c = npar[c]
    return out


@njit(cache=True, nogil=True)
def st_astar(nbr, deg, h_row, start, goal, vres, eres, park_from, goal_last, t_static,
             deadline, max_expansions):  # pragma: no cover - compiled
    """The shortest path of vertices from ``start`` at time 0, or an empty array.

    Returns ``(path, status)``: status 0 found, 1 deadline (``now() > deadline``), 2 none,
    3 more than ``max_expansions`` expansions (-1: no cap).
    """
    n_v = np.int64(nbr.shape[0])
    cap = 1024
    nv = np.empty(cap, np.int32)
    nt = np.empty(cap, np.int64)
    npar = np.empty(cap, np.int32)
    hk1 = np.empty(cap, np.float64)
    hk2 = np.empty(cap, np.float64)
    hval = np.empty(cap, np.int32)
    n_heap = 0
    closed = Dict.empty(types.int64, types.int8)
    nv[0] = start
    nt[0] = 0
    npar[0] = -1
    n_nodes = 1
    n_heap = heap2_push(hk1, hk2, hval, n_heap, float(max(h_row[start], goal_last + 1)),
                        float(h_row[start]), 0)
    n_exp = 0
    while n_heap > 0:
        cur = hval[0]
        n_heap = heap2_pop(hk1, hk2, hval, n_heap)
        v = np.int64(nv[cur])
        t = nt[cur]
        tk = min(t, t_static + 1)
        key = tk * n_v + v
        if key in closed:
            continue
        closed[key] = np.int8(1)
        if v == goal and t > goal_last:
            return trace(nv, npar, cur, t), 0
        n_exp += 1
        if (n_exp & 1023) == 0 and now() > deadline:
            return np.empty(0, np.int32), 1
        if n_exp == max_expansions:
            return np.empty(0, np.int32), 3
        t1 = t + 1
        for k in range(deg[v] + 1):
            u = np.int64(nbr[v, k]) if k < deg[v] else v
            if t1 >= park_from[u]:
                continue
            if (t1 * n_v + u) in vres:
                continue
            if u != v and ((t * n_v + v) * n_v + u) in eres:
                continue
            if (min(t1, t_static + 1) * n_v + u) in closed:
                continue
            (nv, nt, npar), (hk1, hk2, hval), n_nodes, n_heap = push_node(
                (nv, nt, npar), (hk1, hk2, hval), n_nodes, n_heap, u, t1, cur,
                float(max(t1 + h_row[u], goal_last + 1)), float(h_row[u]))
    return np.empty(0, np.int32), 2


@njit(cache=True, nogil=True)
def constrained_path(  # pragma: no cover - compiled
    nbr, deg, h_row, start, goal, cv, ct, eu, ev, et, deadline
):
    """CBS's low level: one agent's shortest path under vertex constraints ``(cv, ct)``
    and edge constraints ``(eu, ev, et)`` (no move ``eu -> ev`` starting at ``et``)."""
    n_v = np.int64(nbr.shape[0])
    vres = Dict.empty(types.int64, types.int64)
    eres = Dict.empty(types.int64, types.int64)
    goal_last = np.int64(-1)
    t_static = np.int64(0)
    for k in range(cv.shape[0]):
        vres[np.int64(ct[k]) * n_v + cv[k]] = 1
        if cv[k] == goal and ct[k] > goal_last:
            goal_last = np.int64(ct[k])
        t_static = max(t_static, np.int64(ct[k]))
    for k in range(eu.shape[0]):
        eres[(np.int64(et[k]) * n_v + eu[k]) * n_v + ev[k]] = 1
        t_static = max(t_static, np.int64(et[k]) + 1)
    park = np.full(nbr.shape[0], BIG, np.int64)
    return st_astar(nbr, deg, h_row, start, goal, vres, eres, park, goal_last, t_static,
                    deadline, -1)


@njit(cache=True, nogil=True)
def prioritized_solve(  # pragma: no cover - compiled
    nbr, deg, dist, start_v, goal_v, first_order, deadline, rng
):
    """Prioritized planning: agents one by one in priority order, each by space-time A*
    around the reserved paths of those before it; on a failure, a fresh random order.

    Returns ``(status, paths, restarts)``: status 0 solved, 1 deadline; ``paths`` is
    ``(T, N)``.
    """
    n = start_v.shape[0]
    n_v = np.int64(nbr.shape[0])
    order = first_order.copy()
    restarts = 0
    while True:
        vres = Dict.empty(types.int64, types.int64)
        eres = Dict.empty(types.int64, types.int64)
        park = np.full(nbr.shape[0], BIG, np.int64)
        last = np.full(nbr.shape[0], -1, np.int64)
        t_static = np.int64(0)
        lengths = np.zeros(n, np.int64)
        plans = []
        ok = True
        timed_out = False
        for k in range(n):
            i = order[k]
            path, st = st_astar(nbr, deg, dist[i], np.int64(start_v[i]), np.int64(goal_v[i]),
                                vres, eres, park, last[goal_v[i]], t_static, deadline, -1)
            if st != 0:
                ok = False
                timed_out = st == 1
                break
            plans.append(path)
            tt = path.shape[0] - 1
            lengths[i] = tt
            for t in range(tt + 1):
                v = np.int64(path[t])
                vres[t * n_v + v] = i
                if t > last[v]:
                    last[v] = t
                if t < tt:
                    u = np.int64(path[t + 1])
                    if u != v:
                        eres[(t * n_v + u) * n_v + v] = i
            park[path[tt]] = tt
            if tt > t_static:
                t_static = tt
        if ok:
            horizon = 0
            for i in range(n):
                horizon = max(horizon, lengths[i])
            out = np.empty((horizon + 1, n), np.int32)
            for k in range(n):
                i = order[k]
                p = plans[k]
                for t in range(horizon + 1):
                    out[t, i] = p[min(t, p.shape[0] - 1)]
            return 0, out, restarts
        if timed_out or now() > deadline:
            return 1, np.empty((0, n), np.int32), restarts
        restarts += 1
        for k in range(n - 1, 0, -1):
            j = rand_int(rng, k + 1)
            tmp = order[k]
            order[k] = order[j]
            order[j] = tmp
