"""Large-neighbourhood refinement of a MAPF solution (as LaCAM3's refiner does).

Repeatedly pick a few agents, take their paths out of a dense space-time occupancy table
holding everyone's paths, replan them one by one (random order) by space-time A* around
the others, and keep the new paths when their sum of costs is not larger. The solution
stays valid at every step. The table ``occ[t * V + v]`` holds the agent on ``v`` at ``t``
(-1: none) up to a horizon ``t_cap``; a swap is two table hits (the other agent on our
target now and on our vertex next), so no edge table is needed.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numba.typed import List

from ..._kernels.heap import heap2_pop, heap2_push
from .clock import now, rand_int
from .pools import grow1
from .stastar import BIG, push_node, trace


@njit(cache=True, nogil=True)
def _mark(occ, park, path, j, n_v):  # pragma: no cover - compiled
    """Write agent ``j``'s path into the table (``j = -1`` erases it)."""
    last = path.shape[0] - 1
    for t in range(last + 1):
        occ[t * n_v + path[t]] = j
    park[path[last]] = last if j >= 0 else BIG


@njit(cache=True, nogil=True)
def _dense_astar(nbr, deg, h_row, start, goal, occ, park, goal_last, t_cap, seen, stamp,
                 deadline, max_expansions):  # pragma: no cover - compiled
    """Space-time A* on the dense table; ``(path, status)`` as ``st_astar``'s, and
    status 2 also when no path ends by ``t_cap``."""
    n_v = np.int64(nbr.shape[0])
    cap = 1024
    nv = np.empty(cap, np.int32)
    nt = np.empty(cap, np.int64)
    npar = np.empty(cap, np.int32)
    hk1 = np.empty(cap, np.float64)
    hk2 = np.empty(cap, np.float64)
    hval = np.empty(cap, np.int32)
    nv[0] = start
    nt[0] = 0
    npar[0] = -1
    n_nodes = 1
    n_heap = heap2_push(hk1, hk2, hval, 0, float(max(h_row[start], goal_last + 1)),
                        float(h_row[start]), 0)
    n_exp = 0
    while n_heap > 0:
        cur = hval[0]
        n_heap = heap2_pop(hk1, hk2, hval, n_heap)
        v = np.int64(nv[cur])
        t = nt[cur]
        key = t * n_v + v
        if seen[key] == stamp:
            continue
        seen[key] = stamp
        if v == goal and t > goal_last:
            return trace(nv, npar, cur, t), 0
        n_exp += 1
        if (n_exp & 1023) == 0 and now() > deadline:
            return np.empty(0, np.int32), 1
        if n_exp == max_expansions:
            return np.empty(0, np.int32), 3
        t1 = t + 1
        if t1 > t_cap:
            continue
        for k in range(deg[v] + 1):
            u = np.int64(nbr[v, k]) if k < deg[v] else v
            if t1 >= park[u] or occ[t1 * n_v + u] >= 0 or seen[t1 * n_v + u] == stamp:
                continue
            if u != v:
                j = occ[t * n_v + u]
                if j >= 0 and occ[t1 * n_v + v] == j:
                    continue
            (nv, nt, npar), (hk1, hk2, hval), n_nodes, n_heap = push_node(
                (nv, nt, npar), (hk1, hk2, hval), n_nodes, n_heap, u, t1, cur,
                float(max(t1 + h_row[u], goal_last + 1)), float(h_row[u]))
    return np.empty(0, np.int32), 2


@njit(cache=True, nogil=True)
def lns_refine(  # pragma: no cover - compiled
    nbr, deg, dist, goal_v, configs, subset_size, max_expansions, deadline, t_origin, rng
):
    """Refine ``configs`` ``(T, N)`` until ``now() > deadline``.

    Returns ``(configs, n_iter, n_better, hist_t, hist_c)``: the refined ``(T', N)``
    configurations and the ``(seconds since t_origin, sum of costs)`` of each
    improvement.
    """
    n = configs.shape[1]
    n_v = np.int64(nbr.shape[0])
    t_cap = np.int64(configs.shape[0] + 64)
    occ = np.full((t_cap + 1) * n_v, -1, np.int32)
    seen = np.zeros((t_cap + 1) * n_v, np.int32)
    stamp = 0
    park = np.full(nbr.shape[0], BIG, np.int64)
    paths = List()
    soc = 0
    for i in range(n):
        last = 0
        for t in range(configs.shape[0] - 1, -1, -1):
            if configs[t, i] != goal_v[i]:
                last = t + 1
                break
        p = configs[: last + 1, i].copy()
        paths.append(p)
        _mark(occ, park, p, i, n_v)
        soc += last
    hist_t = np.empty(64, np.float64)
    hist_c = np.empty(64, np.int64)
    n_hist = 0
    k_sub = min(subset_size, n)
    chosen = np.zeros(n, np.bool_)
    subset = np.empty(k_sub, np.int64)
    n_iter = 0
    n_better = 0
    while now() < deadline:
        n_iter += 1
        # the subset: a delayed agent (when there is one) and random others
        m = 0
        for _ in range(4 * n):
            i = rand_int(rng, n)
            if paths[i].shape[0] - 1 > dist[i, paths[i][0]]:
                subset[0] = i
                chosen[i] = True
                m = 1
                break
        while m < k_sub:
            i = rand_int(rng, n)
            if not chosen[i]:
                chosen[i] = True
                subset[m] = i
                m += 1
        for k in range(m - 1, 0, -1):
            j = rand_int(rng, k + 1)
            tmp = subset[k]
            subset[k] = subset[j]
            subset[j] = tmp
        old_cost = 0
        for k in range(m):
            i = subset[k]
            old_cost += paths[i].shape[0] - 1
            _mark(occ, park, paths[i], -1, n_v)
        new_paths = List()
        new_cost = 0
        ok = True
        for k in range(m):
            i = subset[k]
            g = np.int64(goal_v[i])
            goal_last = np.int64(-1)
            for t in range(t_cap, -1, -1):
                if occ[t * n_v + g] >= 0:
                    goal_last = t
                    break
            stamp += 1
            p, st = _dense_astar(nbr, deg, dist[i], np.int64(paths[i][0]), g, occ, park,
                                 goal_last, t_cap, seen, stamp, deadline, max_expansions)
            if st != 0:
                ok = False
                break
            new_paths.append(p)
            new_cost += p.shape[0] - 1
            _mark(occ, park, p, i, n_v)
        if ok and new_cost <= old_cost:
            for k in range(m):
                paths[subset[k]] = new_paths[k]
            if new_cost < old_cost:
                n_better += 1
                soc += new_cost - old_cost
                if n_hist + 1 > hist_t.shape[0]:
                    hist_t = grow1(hist_t, n_hist + 1)
                    hist_c = grow1(hist_c, n_hist + 1)
                hist_t[n_hist] = now() - t_origin
                hist_c[n_hist] = soc
                n_hist += 1
        else:
            for k in range(len(new_paths)):
                _mark(occ, park, new_paths[k], -1, n_v)
            for k in range(m):
                i = subset[k]
                _mark(occ, park, paths[i], i, n_v)
        for k in range(m):
            chosen[subset[k]] = False
    horizon = 0
    for i in range(n):
        horizon = max(horizon, paths[i].shape[0] - 1)
    out = np.empty((horizon + 1, n), np.int32)
    for i in range(n):
        p = paths[i]
        for t in range(horizon + 1):
            out[t, i] = p[min(t, p.shape[0] - 1)]
    return out, n_iter, n_better, hist_t[:n_hist].copy(), hist_c[:n_hist].copy()
