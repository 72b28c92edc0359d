"""Compiled bidirectional searches: NBA* (exact), average potentials (weighted, w > 1) and
the thesis's published algorithm.

Graph arrays as in :mod:`.search`.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .heap import heap_pop, heap_push
from .search import (
    MODE_LANDMARKS,
    MODE_NONE,
    STATUS_BUDGET,
    STATUS_FOUND,
    STATUS_HEAP_FULL,
    STATUS_NO_PATH,
    edge_weight,
    landmark_bound,
    octile,
)


@njit(cache=True, nogil=True, inline="always")
def _two_sided(v, s, t, W, mode, table, ds, dt, ht, hs):  # pragma: no cover - compiled
    """Store pi_t(v) (to the goal) in ht[v] and pi_s(v) (from the start) in hs[v]: the
    larger of octile and landmark bound (one pass over the landmark row serves both)."""
    if mode == MODE_NONE:
        ht[v] = 0.0
        hs[v] = 0.0
        return
    a = octile(v, t, W)
    b = octile(v, s, W)
    if mode == MODE_LANDMARKS:
        row = table[v]
        for k in range(row.shape[0]):
            x = row[k]
            y = x - dt[k]
            if y < 0.0:
                y = -y
            if y > a:
                a = y
            y = x - ds[k]
            if y < 0.0:
                y = -y
            if y > b:
                b = y
    ht[v] = a
    hs[v] = b


@njit(cache=True, nogil=True, inline="always")
def _potential(v, s, t, W, mode, table, ds, dt, factor, pot, scratch):  # pragma: no cover
    """pot[v] = factor * (pi_t(v) - pi_s(v)) / 2, the average potential (scratch: pi_s)."""
    _two_sided(v, s, t, W, mode, table, ds, dt, pot, scratch)
    pot[v] = factor * 0.5 * (pot[v] - scratch[v])


@njit(cache=True, nogil=True)
def bidir_search(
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
    ds,
    dt,
    factor,
    gf,
    gr,
    parf,
    parr,
    stf,
    str_,
    pot,
    scratch,
    sp,
    qid,
    hkf,
    hvf,
    hkr,
    hvr,
):  # pragma: no cover - compiled
    """Bidirectional search with consistent average potentials.

    Forward keys are gf + factor * p(v), reverse keys gr - factor * p(v), with
    p = (pi_t - pi_s) / 2. The search stops when top_f + top_r >= mu, mu the best
    start-goal cost seen so far; mu is updated whenever a label improves at a cell the
    other side has labelled. Labels are corrected when they improve (stale heap entries
    are skipped), which keeps the rule sound when factor > 1: the result is at most
    factor * optimum. Used for weighted searches (factor = heuristic_weight > 1), where
    this bound is proven. Returns (mu, meet, expansions, status).
    """
    ha = 0.5 * alpha
    capf = hkf.shape[0]
    capr = hkr.shape[0]
    stf[s] = qid
    gf[s] = 0.0
    parf[s] = -1
    str_[t] = qid
    gr[t] = 0.0
    parr[t] = -1
    sp[s] = qid
    _potential(s, s, t, W, mode, table, ds, dt, factor, pot, scratch)
    sp[t] = qid
    _potential(t, s, t, W, mode, table, ds, dt, factor, pot, scratch)
    nf = heap_push(hkf, hvf, 0, pot[s], s)
    nr = heap_push(hkr, hvr, 0, -pot[t], t)
    mu = np.inf
    meet = -1
    if s == t:
        return 0.0, s, 0, STATUS_FOUND
    expansions = 0
    while nf > 0 and nr > 0:
        kf = hkf[0]
        kr = hkr[0]
        if kf + kr >= mu:
            break
        if kf <= kr:
            u = hvf[0]
            nf = heap_pop(hkf, hvf, nf)
            gu = gf[u]
            if kf != gu + pot[u]:
                continue
            expansions += 1
            cu = cval[u]
            m = nbr[u]
            for d in range(8):
                if not (m >> d) & 1:
                    continue
                v = u + offs[d]
                cv = cval[v]
                ng = gu + edge_weight(steps[d], cu, cv, ha, beta)
                if stf[v] != qid:
                    stf[v] = qid
                elif ng >= gf[v]:
                    continue
                gf[v] = ng
                parf[v] = u
                if sp[v] != qid:
                    sp[v] = qid
                    _potential(v, s, t, W, mode, table, ds, dt, factor, pot, scratch)
                if nf >= capf:
                    return mu, meet, expansions, STATUS_HEAP_FULL
                nf = heap_push(hkf, hvf, nf, ng + pot[v], v)
                if str_[v] == qid:
                    c = ng + gr[v]
                    if c < mu:
                        mu = c
                        meet = v
        else:
            u = hvr[0]
            nr = heap_pop(hkr, hvr, nr)
            gu = gr[u]
            if kr != gu - pot[u]:
                continue
            expansions += 1
            cu = cval[u]
            m = nbr[u]
            for d in range(8):
                if not (m >> d) & 1:
                    continue
                v = u + offs[d]
                cv = cval[v]
                ng = gu + edge_weight(steps[d], cu, cv, ha, beta)
                if str_[v] != qid:
                    str_[v] = qid
                elif ng >= gr[v]:
                    continue
                gr[v] = ng
                parr[v] = u
                if sp[v] != qid:
                    sp[v] = qid
                    _potential(v, s, t, W, mode, table, ds, dt, factor, pot, scratch)
                if nr >= capr:
                    return mu, meet, expansions, STATUS_HEAP_FULL
                nr = heap_push(hkr, hvr, nr, ng - pot[v], v)
                if stf[v] == qid:
                    c = ng + gf[v]
                    if c < mu:
                        mu = c
                        meet = v
    if meet < 0:
        return np.inf, -1, expansions, STATUS_NO_PATH
    return mu, meet, expansions, STATUS_FOUND


@njit(cache=True, nogil=True)
def thesis_search(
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
    ds,
    dt,
    costs,
    gf,
    gr,
    parf,
    parr,
    stf,
    str_,
    cf,
    cr,
    qid,
    hkf,
    hvf,
    hkr,
    hvr,
):  # pragma: no cover - compiled
    """The thesis's MLB A* as published (not optimal).

    Heuristic max(landmark bound, Euclidean) * (1 + 5 C[v] / 255); forward and backward
    searches alternate one expansion each, with closed sets, and stop at the first cell
    that both have closed. ``cf``/``cr`` hold the closed stamps. Returns
    (cost via meet, meet, expansions, status).
    """
    ha = 0.5 * alpha
    capf = hkf.shape[0]
    capr = hkr.shape[0]
    stf[s] = qid
    gf[s] = 0.0
    parf[s] = -1
    str_[t] = qid
    gr[t] = 0.0
    parr[t] = -1
    if s == t:
        return 0.0, s, 0, STATUS_FOUND
    nf = heap_push(hkf, hvf, 0, 0.0, s)
    nr = heap_push(hkr, hvr, 0, 0.0, t)
    expansions = 0
    forward = True
    while nf > 0 or nr > 0:
        if forward and nf == 0:
            forward = False
        if not forward and nr == 0:
            forward = True
        if forward:
            u = hvf[0]
            nf = heap_pop(hkf, hvf, nf)
            if cf[u] == qid:
                forward = False
                continue
            cf[u] = qid
            expansions += 1
            if cr[u] == qid:
                return gf[u] + gr[u], u, expansions, STATUS_FOUND
            gu = gf[u]
            tgt = t
            dd = dt
        else:
            u = hvr[0]
            nr = heap_pop(hkr, hvr, nr)
            if cr[u] == qid:
                forward = True
                continue
            cr[u] = qid
            expansions += 1
            if cf[u] == qid:
                return gf[u] + gr[u], u, expansions, STATUS_FOUND
            gu = gr[u]
            tgt = s
            dd = ds
        cu = cval[u]
        m = nbr[u]
        for d in range(8):
            if not (m >> d) & 1:
                continue
            v = u + offs[d]
            cv = cval[v]
            ng = gu + edge_weight(steps[d], cu, cv, ha, beta)
            if forward:
                if cf[v] == qid:
                    continue
                if stf[v] == qid and ng >= gf[v]:
                    continue
                stf[v] = qid
                gf[v] = ng
                parf[v] = u
            else:
                if cr[v] == qid:
                    continue
                if str_[v] == qid and ng >= gr[v]:
                    continue
                str_[v] = qid
                gr[v] = ng
                parr[v] = u
            rv = v // W
            rt = tgt // W
            dx = float((v - rv * W) - (tgt - rt * W))
            dy = float(rv - rt)
            h = max(np.sqrt(dx * dx + dy * dy), landmark_bound(table, v, dd))
            h *= 1.0 + 5.0 * costs[v] / 255.0
            if forward:
                if nf >= capf:
                    return np.inf, -1, expansions, STATUS_HEAP_FULL
                nf = heap_push(hkf, hvf, nf, ng + h, v)
            else:
                if nr >= capr:
                    return np.inf, -1, expansions, STATUS_HEAP_FULL
                nr = heap_push(hkr, hvr, nr, ng + h, v)
        forward = not forward
    return np.inf, -1, expansions, STATUS_NO_PATH


@njit(cache=True, nogil=True)
def nba_search(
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
    ds,
    dt,
    factor,
    gf,
    gr,
    parf,
    parr,
    stf,
    str_,
    ht,
    hs,
    sh,
    closed,
    qid,
    hkf,
    hvf,
    hkr,
    hvr,
    budget,
):  # pragma: no cover - compiled
    """NBA* (Pijls & Post, 2009): bidirectional A* with full one-sided heuristics.

    Forward keys gf + factor * pi_t, reverse keys gr + factor * pi_s (factor = 1 + tie
    break). L is the best start-goal cost seen where labels meet. A cell taken from one side
    is rejected (closed unexpanded) when gf + pi_t >= L or gf + F_r - pi_s >= L, with F_r a
    lower bound of the other side's smallest f (its top key / factor); otherwise it is
    expanded and closed for both sides. The search ends when one side has nothing left
    below L, and L is then optimal (within a relative factor - 1 from the tie break).
    After ``budget`` expansions it gives up with STATUS_BUDGET.
    Returns (L, meet, expansions, status).
    """
    ha = 0.5 * alpha
    capf = hkf.shape[0]
    capr = hkr.shape[0]
    stf[s] = qid
    gf[s] = 0.0
    parf[s] = -1
    str_[t] = qid
    gr[t] = 0.0
    parr[t] = -1
    if s == t:
        return 0.0, s, 0, STATUS_FOUND
    sh[s] = qid
    _two_sided(s, s, t, W, mode, table, ds, dt, ht, hs)
    sh[t] = qid
    _two_sided(t, s, t, W, mode, table, ds, dt, ht, hs)
    nf = heap_push(hkf, hvf, 0, factor * ht[s], s)
    nr = heap_push(hkr, hvr, 0, factor * hs[t], t)
    best = np.inf
    meet = -1
    expansions = 0
    while nf > 0 and nr > 0:
        forward = nf <= nr  # the side with fewer open cells
        if forward:
            k = hkf[0]
            x = hvf[0]
            nf = heap_pop(hkf, hvf, nf)
            if closed[x] == qid or k != gf[x] + factor * ht[x]:
                continue
            closed[x] = qid
            gx = gf[x]
            if gx + ht[x] >= best:
                continue
            if nr > 0 and gx + hkr[0] / factor - hs[x] >= best:
                continue
        else:
            k = hkr[0]
            x = hvr[0]
            nr = heap_pop(hkr, hvr, nr)
            if closed[x] == qid or k != gr[x] + factor * hs[x]:
                continue
            closed[x] = qid
            gx = gr[x]
            if gx + hs[x] >= best:
                continue
            if nf > 0 and gx + hkf[0] / factor - ht[x] >= best:
                continue
        expansions += 1
        if expansions > budget:
            return best, meet, expansions, STATUS_BUDGET
        cu = cval[x]
        m = nbr[x]
        for d in range(8):
            if not (m >> d) & 1:
                continue
            y = x + offs[d]
            if closed[y] == qid:
                continue
            cv = cval[y]
            ng = gx + edge_weight(steps[d], cu, cv, ha, beta)
            if sh[y] != qid:
                sh[y] = qid
                _two_sided(y, s, t, W, mode, table, ds, dt, ht, hs)
            if forward:
                if stf[y] == qid and ng >= gf[y]:
                    continue
                stf[y] = qid
                gf[y] = ng
                parf[y] = x
                if nf >= capf:
                    return best, meet, expansions, STATUS_HEAP_FULL
                nf = heap_push(hkf, hvf, nf, ng + factor * ht[y], y)
                if str_[y] == qid:
                    c = ng + gr[y]
                    if c < best:
                        best = c
                        meet = y
            else:
                if str_[y] == qid and ng >= gr[y]:
                    continue
                str_[y] = qid
                gr[y] = ng
                parr[y] = x
                if nr >= capr:
                    return best, meet, expansions, STATUS_HEAP_FULL
                nr = heap_push(hkr, hvr, nr, ng + factor * hs[y], y)
                if stf[y] == qid:
                    c = ng + gf[y]
                    if c < best:
                        best = c
                        meet = y
    if meet < 0:
        return np.inf, -1, expansions, STATUS_NO_PATH
    return best, meet, expansions, STATUS_FOUND
