"""Compiled search with a goal field: the goal as one more landmark, partly computed.

A *goal field* is the closed set of an exact backward A* from the goal t towards a cell s0
(landmark bound to s0 as its heuristic, consistent, no tie-break factor), on some map M:

  gb    float64[N]  g of the backward search: for a closed cell, d_M(v, t) exactly,
  cb    int32[N]    cb[v] == fid marks v closed by it,
  F     float       the key of its last pop, d_M(s0, t): every cell not closed has
                    d_M(v, t) + pi_s0(v) >= F, pi_s0 the landmark-or-octile bound to s0.

So lb(v) = gb[v] on closed cells and F - pi_s0(v) elsewhere is a lower bound of d_M(v, t),
and consistent on M (on every edge: between closed cells gb is exact; from a closed u to
an open v, gb[u] + pi_s0(u) <= F and pi_s0 is consistent; between open cells as pi_s0).
On any map whose moves are a subset of M's with the same weights (cells only made
impassable since), the moves are fewer and no cheaper, so lb stays a consistent lower
bound there; the forward search keys g + factor * max(octile, landmark bound, lb).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .heap import heap_pop, heap_push
from .search import (
    STATUS_BUDGET,
    STATUS_FOUND,
    STATUS_HEAP_FULL,
    STATUS_NO_PATH,
    edge_weight,
    landmark_bound,
    octile,
)


@njit(cache=True, nogil=True, inline="always")
def field_bound(v, t, s0, W, table, dt, ds0, gb, cb, fid, F, hl, ls,
                epoch):  # pragma: no cover - compiled
    """max(octile to t, landmark bound to t, lb(v)) with the field's lb (module docstring);
    on a closed cell just gb[v], exact on the field's map and so the largest of them; on a
    cell learned this epoch (``ls[v] == epoch``) the learned bound hl[v], larger still."""
    if ls[v] == epoch:
        return hl[v]
    if cb[v] == fid:
        return gb[v]
    a = octile(v, t, W)
    b = octile(v, s0, W)
    row = table[v]
    for k in range(row.shape[0]):
        x = row[k]
        y = x - dt[k]
        if y < 0.0:
            y = -y
        if y > a:
            a = y
        y = x - ds0[k]
        if y < 0.0:
            y = -y
        if y > b:
            b = y
    lb = F - b
    if lb > a:
        return lb
    return a


@njit(cache=True, nogil=True)
def field_search(
    cval,
    nbr,
    offs,
    steps,
    W,
    alpha,
    beta,
    s,
    t,
    table,
    dt,
    factor,
    s0,
    ds0,
    gb,
    cb,
    fid,
    F,
    hl,
    ls,
    epoch,
    order,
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
    """Best-first search from s to t with keys g + factor * field_bound (factor >= 1), as
    :func:`planners._kernels.search.uni_search` with the goal field's heuristic; the
    expanded cells go to ``order`` in turn (for :func:`learn`).
    Returns (g[t], expansions, status)."""
    ha = 0.5 * alpha
    cap = hk.shape[0]
    st[s] = qid
    g[s] = 0.0
    par[s] = -1
    hs = factor * field_bound(s, t, s0, W, table, dt, ds0, gb, cb, fid, F, hl, ls, epoch)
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
        order[expansions] = u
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
                hc[v] = factor * field_bound(v, t, s0, W, table, dt, ds0, gb, cb, fid, F, hl,
                                             ls, epoch)
            elif ng >= g[v]:
                continue
            g[v] = ng
            par[v] = u
            if n >= cap:
                return np.inf, expansions, STATUS_HEAP_FULL
            n = heap_push(hk, hv, n, ng + hc[v], v)
    return np.inf, expansions, STATUS_NO_PATH


@njit(cache=True, nogil=True)
def field_build(
    cval,
    nbr,
    offs,
    steps,
    W,
    alpha,
    beta,
    t,
    s0,
    table,
    ds0,
    slack,
    budget,
    gb,
    par,
    st,
    hc,
    cb,
    fid,
    hk,
    hv,
):  # pragma: no cover - compiled
    """The goal field: an exact A* from t towards s0 (keys gb + pi_s0, no tie-break) that
    goes on past s0 while its keys stay within ``(1 + slack) * d(s0, t)`` and its
    expansions within ``budget`` (a wider closed set: exact bounds off the first path).
    Closed cells get ``cb == fid``; ``par`` holds the tree (root t).

    Returns (d(s0, t), F, expansions, status): F the heap's top key when it stopped, a
    lower bound of gb + pi_s0 on every cell not closed (inf when none is left).
    """
    ha = 0.5 * alpha
    cap = hk.shape[0]
    st[t] = fid
    gb[t] = 0.0
    par[t] = -1
    h0 = max(octile(t, s0, W), landmark_bound(table, t, ds0))
    hc[t] = h0
    n = heap_push(hk, hv, 0, h0, t)
    expansions = 0
    found = np.inf
    stop = np.inf
    while n > 0:
        k = hk[0]
        if k > stop or (expansions >= budget and found < np.inf):
            return found, k, expansions, STATUS_FOUND
        u = hv[0]
        n = heap_pop(hk, hv, n)
        gu = gb[u]
        if cb[u] == fid or k != gu + hc[u]:
            continue
        cb[u] = fid
        if u == s0:
            found = gu
            stop = (1.0 + slack) * gu
        expansions += 1
        cu = cval[u]
        m = nbr[u]
        for d in range(8):
            if not (m >> d) & 1:
                continue
            v = u + offs[d]
            if cb[v] == fid:
                continue
            ng = gu + edge_weight(steps[d], cu, cval[v], ha, beta)
            if st[v] != fid:
                st[v] = fid
                hc[v] = max(octile(v, s0, W), landmark_bound(table, v, ds0))
            elif ng >= gb[v]:
                continue
            gb[v] = ng
            par[v] = u
            if n >= cap:
                return found, 0.0, expansions, STATUS_HEAP_FULL
            n = heap_push(hk, hv, n, ng + hc[v], v)
    if found == np.inf:
        return found, np.inf, expansions, STATUS_NO_PATH
    return found, np.inf, expansions, STATUS_FOUND


@njit(cache=True, nogil=True)
def learn(order, n, g, cost, hl, ls, epoch):  # pragma: no cover - compiled
    """Adaptive A*'s update (Koenig and Likhachev, 2005) after a search that found ``cost``:
    hl[u] = cost - g[u] on the ``n`` cells it expanded (``order``), marked learned this
    epoch. On each of them it is d(u, t) or less on the map of that search and on every
    map with no cheaper move, and no lower than the bound the search used there
    (g + h <= cost when expanded), so the bound stays consistent."""
    for i in range(n):
        u = order[i]
        hl[u] = cost - g[u]
        ls[u] = epoch


@njit(cache=True, nogil=True)
def note_opened(flat, ok, ref, marks):  # pragma: no cover - compiled
    """Cells ``flat`` are passable now where ``ok``: mark those impassable in ``ref`` (the
    field's map) and unmark the others; return the change in the number marked."""
    delta = 0
    for i in range(flat.shape[0]):
        c = flat[i]
        m = ok[i] and not ref[c]
        if m != marks[c]:
            delta += 1 if m else -1
            marks[c] = m
    return delta
