"""Compiled search kernels: heuristics, one-directional best-first search (the cost fields
of landmark tables are in :mod:`planners._kernels.fields`).

The kernels take flat arrays only. A graph is given by:
  cval  float64[N]  each cell's cost value in the edge formula,
  nbr   uint8[N]    bit d set when the move in direction d is allowed from that cell,
  offs  int64[8]    flat-index offset of direction d,
  steps float64[8]  step length of direction d [cells].
Edge weight u -> v in direction d:
  steps[d] * (1 + ha * (cval[u] + cval[v]) + beta * |cval[u] - cval[v]|), ha = alpha / 2.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .heap import heap_pop, heap_push

SQRT2M1 = np.sqrt(2.0) - 1.0

MODE_NONE = 0
MODE_OCTILE = 1
MODE_LANDMARKS = 2

STATUS_FOUND = 0
STATUS_NO_PATH = 1
STATUS_HEAP_FULL = 2
STATUS_BUDGET = 3


@njit(cache=True, nogil=True, inline="always")
def edge_weight(step, cu, cv, ha, beta):  # pragma: no cover - compiled
    """The cost model's weight of a move of length ``step`` between cost values cu, cv."""
    return step * (1.0 + ha * (cu + cv) + beta * abs(cu - cv))


@njit(cache=True, nogil=True, inline="always")
def octile(u, t, W):  # pragma: no cover - compiled
    ru = u // W
    rt = t // W
    dr = abs(ru - rt)
    dc = abs((u - ru * W) - (t - rt * W))
    if dr > dc:
        return dr + SQRT2M1 * dc
    return dc + SQRT2M1 * dr


@njit(cache=True, nogil=True, inline="always")
def landmark_bound(table, v, dt):  # pragma: no cover - compiled
    """max over landmarks |d(L, v) - d(L, t)|; rows of both infinite (NaN) are skipped."""
    best = 0.0
    row = table[v]
    for k in range(row.shape[0]):
        x = row[k] - dt[k]
        if x < 0.0:
            x = -x
        if x > best:
            best = x
    return best


@njit(cache=True, nogil=True, inline="always")
def heuristic(v, t, W, mode, table, dt):  # pragma: no cover - compiled
    if mode == MODE_NONE:
        return 0.0
    h = octile(v, t, W)
    if mode == MODE_LANDMARKS:
        lb = landmark_bound(table, v, dt)
        if lb > h:
            h = lb
    return h


@njit(cache=True, nogil=True)
def uni_search(
    cval,
    nbr,
    offs,
    steps,
    W,
    alpha,
    beta,
    s,
    t,
    mode,
    table,
    dt,
    factor,
    g,
    par,
    st,
    hc,
    closed,
    qid,
    hk,
    hv,
    budget,
):  # pragma: no cover - compiled
    """Best-first search from s to t with keys g + factor * h (factor >= 1).

    Dijkstra (mode 0), A* (octile) or ALT (landmarks and octile). A cell is expanded once
    (``closed[v] == qid`` after): with a consistent h and no re-expansions the cost is at
    most factor * optimum (weighted A*'s bound), and the tiny inconsistency of the tie-break
    factor cannot set off waves of re-expansions. ``st[v] == qid`` marks v's g, par and hc
    as set this query. After ``budget`` expansions it gives up with STATUS_BUDGET.
    Returns (g[t], expansions, status).
    """
    ha = 0.5 * alpha
    cap = hk.shape[0]
    st[s] = qid
    g[s] = 0.0
    par[s] = -1
    hs = factor * heuristic(s, t, W, mode, table, dt)
    hc[s] = hs
    n = heap_push(hk, hv, 0, hs, s)
    expansions = 0
    while n > 0:
        k = hk[0]
        u = hv[0]
        n = heap_pop(hk, hv, n)
        gu = g[u]
        if closed[u] == qid or k != gu + hc[u]:
            continue
        if u == t:
            return gu, expansions, STATUS_FOUND
        closed[u] = qid
        expansions += 1
        if expansions > budget:
            return np.inf, expansions, STATUS_BUDGET
        cu = cval[u]
        m = nbr[u]
        for d in range(8):
            if not (m >> d) & 1:
                continue
            v = u + offs[d]
            if closed[v] == qid:
                continue
            cv = cval[v]
            ng = gu + edge_weight(steps[d], cu, cv, ha, beta)
            if st[v] != qid:
                st[v] = qid
                hc[v] = factor * heuristic(v, t, W, mode, table, dt)
            elif ng >= g[v]:
                continue
            g[v] = ng
            par[v] = u
            if n >= cap:
                return np.inf, expansions, STATUS_HEAP_FULL
            n = heap_push(hk, hv, n, ng + hc[v], v)
    return np.inf, expansions, STATUS_NO_PATH


@njit(cache=True, nogil=True)
def trace(par, end):  # pragma: no cover - compiled
    """Flat cells from the root of the parent chain to ``end`` (root first)."""
    count = 0
    v = end
    while v != -1:
        count += 1
        v = par[v]
    out = np.empty(count, dtype=np.int64)
    v = end
    i = count - 1
    while v != -1:
        out[i] = v
        i -= 1
        v = par[v]
    return out


@njit(cache=True, nogil=True)
def join(par_f, par_r, meet):  # pragma: no cover - compiled
    """Start-to-goal cells through ``meet``: forward chain, then the reverse chain."""
    head = trace(par_f, meet)
    count = 0
    v = par_r[meet]
    while v != -1:
        count += 1
        v = par_r[v]
    out = np.empty(head.shape[0] + count, dtype=np.int64)
    out[: head.shape[0]] = head
    i = head.shape[0]
    v = par_r[meet]
    while v != -1:
        out[i] = v
        i += 1
        v = par_r[v]
    return out
