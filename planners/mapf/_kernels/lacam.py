"""LaCAM (Okumura, AAAI 2023) and LaCAM* (Okumura, IJCAI 2023).

The high level is a depth-first search over configurations (one vertex per agent); each
high-level node keeps a low-level constraint tree, searched breadth first, whose nodes
fix the next vertex of the first ``depth`` agents in the node's priority order. PIBT
completes a configuration under those constraints. Configurations are hashed into an
open-addressing table of node ids (full comparison on a hash match).

LaCAM* keeps searching after the first solution: every edge between configurations is
remembered, a revisit propagates cheaper costs Dijkstra-style, and nodes whose
``g + h`` cannot beat the best solution are pruned. The edge cost is the number of agents
that are not resting on their goals (the sum-of-loss objective, which LaCAM* optimises).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .clock import now, rand_int
from .pibt import initial_priorities, order_of, pibt, update_priorities
from .pools import grow1, grow2

_EMPTY = np.int32(-1)


@njit(cache=True, nogil=True)
def _hash(conf):  # pragma: no cover - compiled
    h = np.uint64(14695981039346656037)
    for i in range(conf.shape[0]):
        h = (h ^ np.uint64(conf[i])) * np.uint64(1099511628211)
    return h ^ (h >> np.uint64(29))


@njit(cache=True, nogil=True)
def _same(a, b):  # pragma: no cover - compiled
    for i in range(a.shape[0]):
        if a[i] != b[i]:
            return False
    return True


@njit(cache=True, nogil=True)
def _edge_cost(a, b, goal_v):  # pragma: no cover - compiled
    """Agents not resting on their goals over the step a -> b."""
    c = 0
    for i in range(a.shape[0]):
        if a[i] != goal_v[i] or b[i] != goal_v[i]:
            c += 1
    return c


@njit(cache=True, nogil=True)
def _h_value(dist, conf):  # pragma: no cover - compiled
    s = 0
    for i in range(conf.shape[0]):
        s += dist[i, conf[i]]
    return s


@njit(cache=True, nogil=True)
def _chain_soc(goal_h, parent, conf_pool, goal_v):  # pragma: no cover - compiled
    """Sum of costs of the path from the root to ``goal_h`` along parent pointers."""
    n = goal_v.shape[0]
    depth = 0
    h = goal_h
    while parent[h] >= 0:
        depth += 1
        h = parent[h]
    arrive = np.full(n, -1, np.int64)
    left = n
    h = goal_h
    t = depth
    while h >= 0 and left > 0:
        for i in range(n):
            if arrive[i] < 0 and conf_pool[h, i] != goal_v[i]:
                arrive[i] = t + 1
                left -= 1
        h = parent[h]
        t -= 1
    s = 0
    for i in range(n):
        if arrive[i] > 0:
            s += arrive[i]
    return s


@njit(cache=True, nogil=True)
def lacam_solve(  # pragma: no cover - compiled
    nbr, deg, dist, start_v, goal_v, time_limit, anytime, anytime_share, swap, max_nodes, rng
):
    """LaCAM (``anytime=False``) or LaCAM* (``anytime=True``).

    LaCAM* searches on for ``anytime_share`` of the time left after its first solution
    (1.0: until the time limit). ``swap`` turns on PIBT's swap operation.

    Returns ``(status, configs, hist_t, hist_soc, n_high, n_iter)``: status 0 solved,
    1 time limit before any solution, 2 proven unsolvable (search space exhausted),
    3 node limit before any solution, 4 LaCAM* with its solution proven optimal (for the
    sum of loss); ``configs`` is ``(T, N)``; ``hist_*`` the improving solutions.
    """
    t0 = now()
    n = start_v.shape[0]
    n_v = nbr.shape[0]
    # high-level nodes
    cap_h = 1024
    h_conf = np.empty((cap_h, n), np.int32)
    h_prio = np.empty((cap_h, n), np.float64)
    h_order = np.empty((cap_h, n), np.int32)
    h_parent = np.empty(cap_h, np.int32)
    h_g = np.empty(cap_h, np.int64)
    h_h = np.empty(cap_h, np.int64)
    h_qhead = np.empty(cap_h, np.int32)
    h_qtail = np.empty(cap_h, np.int32)
    h_edges = np.empty(cap_h, np.int32)
    h_hash = np.empty(cap_h, np.uint64)
    n_h = 0
    # low-level nodes: a constraint (who, where) on top of the parent's constraints
    cap_l = 4096
    l_parent = np.empty(cap_l, np.int32)
    l_who = np.empty(cap_l, np.int32)
    l_where = np.empty(cap_l, np.int32)
    l_depth = np.empty(cap_l, np.int32)
    l_next = np.empty(cap_l, np.int32)
    n_l = 0
    # LaCAM* neighbour lists
    cap_e = 4096
    e_to = np.empty(cap_e, np.int32)
    e_next = np.empty(cap_e, np.int32)
    n_e = 0
    # explored table
    cap_t = 4096
    table = np.full(cap_t, -1, np.int32)
    # open stack, Dijkstra queue
    open_s = np.empty(1024, np.int32)
    n_open = 0
    dq = np.empty(1024, np.int32)
    # history of improving solutions
    hist_t = np.empty(64, np.float64)
    hist_c = np.empty(64, np.int64)
    n_hist = 0
    # PIBT scratch
    occ_now = np.full(n_v, -1, np.int32)
    occ_next = np.full(n_v, -1, np.int32)
    cand = np.empty((n, 5), np.int32)
    ckey = np.empty((n, 5), np.float64)
    q_to = np.full(n, -1, np.int32)
    nb = np.empty(5, np.int32)
    cons = np.empty(n, np.int32)

    # root
    h_conf[0] = start_v
    initial_priorities(dist, start_v, h_prio[0])
    h_order[0] = order_of(h_prio[0])
    h_parent[0] = -1
    h_g[0] = 0
    h_h[0] = _h_value(dist, start_v)
    h_edges[0] = -1
    h_hash[0] = _hash(start_v)
    l_parent[0] = -1
    l_depth[0] = 0
    l_next[0] = -1
    n_l = 1
    h_qhead[0] = 0
    h_qtail[0] = 0
    n_h = 1
    table[np.int64(h_hash[0] & np.uint64(cap_t - 1))] = 0
    open_s[0] = 0
    n_open = 1
    goal_h = -1
    status = 2
    search_limit = time_limit
    n_iter = 0
    while n_open > 0:
        n_iter += 1
        if (n_iter & 31) == 0 and now() - t0 > search_limit:
            status = 1
            break
        hcur = open_s[n_open - 1]
        if h_qhead[hcur] < 0:
            n_open -= 1
            continue
        if goal_h >= 0 and h_g[hcur] + h_h[hcur] >= h_g[goal_h]:
            n_open -= 1
            continue
        if goal_h < 0 and h_h[hcur] == 0:
            goal_h = hcur
            hist_t[0] = now() - t0
            hist_c[0] = _chain_soc(goal_h, h_parent, h_conf, goal_v)
            n_hist = 1
            search_limit = hist_t[0] + anytime_share * (time_limit - hist_t[0])
            if not anytime:
                status = 0
                break
            n_open -= 1
            continue
        # pop the low-level node
        lcur = h_qhead[hcur]
        h_qhead[hcur] = l_next[lcur]
        conf = h_conf[hcur]
        depth = l_depth[lcur]
        # expand the low-level tree: the next agent in order, every move, shuffled
        if depth < n:
            i = h_order[hcur, depth]
            v = conf[i]
            k_n = deg[v] + 1
            for k in range(deg[v]):
                nb[k] = nbr[v, k]
            nb[k_n - 1] = v
            for k in range(k_n - 1, 0, -1):
                j = rand_int(rng, k + 1)
                tmp = nb[k]
                nb[k] = nb[j]
                nb[j] = tmp
            if n_l + k_n > l_parent.shape[0]:
                l_parent = grow1(l_parent, n_l + k_n)
                l_who = grow1(l_who, n_l + k_n)
                l_where = grow1(l_where, n_l + k_n)
                l_depth = grow1(l_depth, n_l + k_n)
                l_next = grow1(l_next, n_l + k_n)
            for k in range(k_n):
                l_parent[n_l] = lcur
                l_who[n_l] = i
                l_where[n_l] = nb[k]
                l_depth[n_l] = depth + 1
                l_next[n_l] = -1
                if h_qhead[hcur] < 0:
                    h_qhead[hcur] = n_l
                else:
                    l_next[h_qtail[hcur]] = n_l
                h_qtail[hcur] = n_l
                n_l += 1
        # configuration generation: constraints, then PIBT in priority order
        for a in range(n):
            occ_now[conf[a]] = a
            q_to[a] = -1
        ok = True
        m = 0
        lc = lcur
        while l_depth[lc] > 0:
            a = l_who[lc]
            u = l_where[lc]
            cons[m] = u
            m += 1
            if occ_next[u] >= 0:
                ok = False
            else:
                b = occ_now[u]
                # a moves conf[a] -> u; swap if the agent on u moves to conf[a]
                if b >= 0 and b != a and q_to[b] == conf[a]:
                    ok = False
            if not ok:
                break
            q_to[a] = u
            occ_next[u] = a
            lc = l_parent[lc]
        if ok:
            order = h_order[hcur]
            for k in range(n):
                a = order[k]
                if q_to[a] < 0:
                    if not pibt(a, nbr, deg, dist, goal_v, occ_now, occ_next, conf, q_to,
                                cand, ckey, rng, swap):
                        ok = False
                        break
        # clean the scratch
        for a in range(n):
            occ_now[conf[a]] = -1
            if q_to[a] >= 0:
                occ_next[q_to[a]] = -1
        for k in range(m):
            occ_next[cons[k]] = -1
        if not ok:
            continue
        # explored?
        hv = _hash(q_to)
        mask = np.uint64(table.shape[0] - 1)
        slot = np.int64(hv & mask)
        found = -1
        while table[slot] >= 0:
            hid = table[slot]
            if h_hash[hid] == hv and _same(h_conf[hid], q_to):
                found = hid
                break
            slot = np.int64((np.uint64(slot) + np.uint64(1)) & mask)
        if anytime:
            # remember the edge hcur -> found/new
            tgt = found if found >= 0 else n_h
            if tgt != hcur:
                if n_e + 1 > e_to.shape[0]:
                    e_to = grow1(e_to, n_e + 1)
                    e_next = grow1(e_next, n_e + 1)
                e_to[n_e] = tgt
                e_next[n_e] = h_edges[hcur]
                h_edges[hcur] = n_e
                n_e += 1
        if found >= 0:
            if anytime and found != hcur:
                # Dijkstra-style propagation of a cheaper cost from hcur
                dq[0] = hcur
                dh = 0
                dt = 1
                while dh < dt:
                    f = dq[dh]
                    dh += 1
                    e = h_edges[f]
                    while e >= 0:
                        to = e_to[e]
                        gv = h_g[f] + _edge_cost(h_conf[f], h_conf[to], goal_v)
                        if gv < h_g[to]:
                            h_g[to] = gv
                            h_parent[to] = f
                            if dt + 1 > dq.shape[0]:
                                # compact, then grow
                                dq[: dt - dh] = dq[dh:dt].copy()
                                dt -= dh
                                dh = 0
                                dq = grow1(dq, dt + 1)
                            dq[dt] = to
                            dt += 1
                            if to == goal_h:
                                if n_hist + 1 > hist_t.shape[0]:
                                    hist_t = grow1(hist_t, n_hist + 1)
                                    hist_c = grow1(hist_c, n_hist + 1)
                                hist_t[n_hist] = now() - t0
                                hist_c[n_hist] = _chain_soc(goal_h, h_parent, h_conf, goal_v)
                                n_hist += 1
                            if goal_h >= 0 and h_g[to] + h_h[to] < h_g[goal_h]:
                                open_s = grow1(open_s, n_open + 1)
                                open_s[n_open] = to
                                n_open += 1
                        e = e_next[e]
            if goal_h < 0 or h_g[found] + h_h[found] < h_g[goal_h]:
                open_s = grow1(open_s, n_open + 1)
                open_s[n_open] = found
                n_open += 1
            continue
        # a new high-level node
        if n_h >= max_nodes:
            status = 3
            break
        if n_h + 1 > h_parent.shape[0]:
            h_conf = grow2(h_conf, n_h + 1)
            h_prio = grow2(h_prio, n_h + 1)
            h_order = grow2(h_order, n_h + 1)
            h_parent = grow1(h_parent, n_h + 1)
            h_g = grow1(h_g, n_h + 1)
            h_h = grow1(h_h, n_h + 1)
            h_qhead = grow1(h_qhead, n_h + 1)
            h_qtail = grow1(h_qtail, n_h + 1)
            h_edges = grow1(h_edges, n_h + 1)
            h_hash = grow1(h_hash, n_h + 1)
        hn = n_h
        n_h += 1
        h_conf[hn] = q_to
        update_priorities(dist, q_to, h_prio[hcur], h_prio[hn])
        h_order[hn] = order_of(h_prio[hn])
        h_parent[hn] = hcur
        h_g[hn] = h_g[hcur] + _edge_cost(h_conf[hcur], q_to, goal_v)
        h_h[hn] = _h_value(dist, q_to)
        h_edges[hn] = -1
        h_hash[hn] = hv
        if n_l + 1 > l_parent.shape[0]:
            l_parent = grow1(l_parent, n_l + 1)
            l_who = grow1(l_who, n_l + 1)
            l_where = grow1(l_where, n_l + 1)
            l_depth = grow1(l_depth, n_l + 1)
            l_next = grow1(l_next, n_l + 1)
        l_parent[n_l] = -1
        l_depth[n_l] = 0
        l_next[n_l] = -1
        h_qhead[hn] = n_l
        h_qtail[hn] = n_l
        n_l += 1
        table[slot] = hn
        if 2 * n_h > table.shape[0]:
            table = np.full(2 * table.shape[0], -1, np.int32)
            mask = np.uint64(table.shape[0] - 1)
            for hid in range(n_h):
                s2 = np.int64(h_hash[hid] & mask)
                while table[s2] >= 0:
                    s2 = np.int64((np.uint64(s2) + np.uint64(1)) & mask)
                table[s2] = hid
        if goal_h < 0 or h_g[hn] + h_h[hn] < h_g[goal_h]:
            open_s = grow1(open_s, n_open + 1)
            open_s[n_open] = hn
            n_open += 1
    if goal_h >= 0:
        if status == 2:
            status = 4  # LaCAM*: open exhausted with a solution: optimal
        else:
            status = 0
        depth = 0
        h = goal_h
        while h_parent[h] >= 0:
            depth += 1
            h = h_parent[h]
        out = np.empty((depth + 1, n), np.int32)
        h = goal_h
        for t in range(depth, -1, -1):
            out[t] = h_conf[h]
            h = h_parent[h]
    else:
        out = np.empty((0, n), np.int32)
    return status, out, hist_t[:n_hist].copy(), hist_c[:n_hist].copy(), n_h, n_iter
