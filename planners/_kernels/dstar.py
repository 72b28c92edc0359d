"""Compiled D* Lite (Koenig & Likhachev, 2002) on the 8-connected grid graph.

The search runs from the goal towards the start. State arrays (flat, N cells): g, rhs, the
key each open cell was queued with (key1, key2) and an open flag. The heap is lazy: an
entry is live only while the cell is open and queued with that key. ``state`` holds
[heap size, expansions].
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .edits import set_cells
from .heap import _less2, heap2_pop, heap2_push
from .search import edge_weight, octile


@njit(cache=True, nogil=True, inline="always")
def _w(cval, steps, ha, beta, u, v, d):  # pragma: no cover - compiled
    cu = cval[u]
    cv = cval[v]
    return edge_weight(steps[d], cu, cv, ha, beta)


@njit(cache=True, nogil=True)
def _queue(v, g, rhs, key1, key2, inopen, hk1, hk2, hv, state, start, W, km):  # pragma: no cover
    """UpdateVertex's queue part: (re)queue v when inconsistent, else take it out."""
    if g[v] != rhs[v]:
        m = min(g[v], rhs[v])
        a = m + octile(start, v, W) + km
        if inopen[v] == 1 and key1[v] == a and key2[v] == m:
            return True
        inopen[v] = 1
        key1[v] = a
        key2[v] = m
        n = state[0]
        if n >= hk1.shape[0]:
            return False
        state[0] = heap2_push(hk1, hk2, hv, n, a, m, v)
    else:
        inopen[v] = 0
    return True


@njit(cache=True, nogil=True)
def _best_rhs(v, cval, nbr, offs, steps, ha, beta, g):  # pragma: no cover - compiled
    best = np.inf
    m = nbr[v]
    for d in range(8):
        if (m >> d) & 1:
            s = v + offs[d]
            x = _w(cval, steps, ha, beta, v, s, d) + g[s]
            if x < best:
                best = x
    return best


@njit(cache=True, nogil=True)
def compute_shortest_path(
    cval,
    nbr,
    offs,
    steps,
    W,
    alpha,
    beta,
    start,
    goal,
    km,
    g,
    rhs,
    key1,
    key2,
    inopen,
    hk1,
    hk2,
    hv,
    state,
):  # pragma: no cover
    """ComputeShortestPath of D* Lite. Returns False, before starting an expansion, when the
    heap may not hold what it would push (the caller grows the heap and calls again)."""
    ha = 0.5 * alpha
    while True:
        n = state[0]
        if n + 10 > hk1.shape[0]:
            return False
        while n > 0:
            v = hv[0]
            if inopen[v] == 1 and hk1[0] == key1[v] and hk2[0] == key2[v]:
                break
            n = heap2_pop(hk1, hk2, hv, n)
        state[0] = n
        ms = min(g[start], rhs[start])
        s1 = ms + km  # octile(start, start) == 0
        if n == 0:
            return True
        t1 = hk1[0]
        t2 = hk2[0]
        # TopKey < CalculateKey(start), with key1 ties widened by a relative 1e-9: keys are
        # float sums (g + h + km) whose rounding must not end the search early. Going on a
        # little longer is always safe.
        tol = 1e-9 * max(1.0, abs(s1))
        if not (t1 < s1 - tol or (t1 <= s1 + tol and t2 <= ms) or rhs[start] > g[start]):
            return True
        u = hv[0]
        mu = min(g[u], rhs[u])
        n1 = mu + octile(start, u, W) + km
        if _less2(t1, t2, n1, mu):
            state[0] = heap2_pop(hk1, hk2, hv, n)
            inopen[u] = 0
            if not _queue(u, g, rhs, key1, key2, inopen, hk1, hk2, hv, state, start, W, km):
                return False
            continue
        state[0] = heap2_pop(hk1, hk2, hv, n)
        inopen[u] = 0
        state[1] += 1
        m = nbr[u]
        if g[u] > rhs[u]:
            g[u] = rhs[u]
            gu = g[u]
            for d in range(8):
                if (m >> d) & 1:
                    s = u + offs[d]
                    if s != goal:
                        x = _w(cval, steps, ha, beta, s, u, d) + gu
                        if x < rhs[s]:
                            rhs[s] = x
                    if not _queue(s, g, rhs, key1, key2, inopen, hk1, hk2, hv, state, start, W, km):
                        return False
        else:
            g[u] = np.inf
            if u != goal:
                rhs[u] = _best_rhs(u, cval, nbr, offs, steps, ha, beta, g)
            if not _queue(u, g, rhs, key1, key2, inopen, hk1, hk2, hv, state, start, W, km):
                return False
            for d in range(8):
                if (m >> d) & 1:
                    s = u + offs[d]
                    if s != goal:
                        rhs[s] = _best_rhs(s, cval, nbr, offs, steps, ha, beta, g)
                    if not _queue(s, g, rhs, key1, key2, inopen, hk1, hk2, hv, state, start, W, km):
                        return False


@njit(cache=True, nogil=True)
def apply_changes(
    cells,
    values,
    ok,
    cval,
    passable,
    nbr,
    offs,
    steps,
    H,
    W,
    alpha,
    beta,
    corner_cutting,
    start,
    goal,
    km,
    g,
    rhs,
    key1,
    key2,
    inopen,
    hk1,
    hk2,
    hv,
    state,
):  # pragma: no cover - compiled
    """Set new cost values and passability of ``cells``, fix the moves around them and
    update the vertices whose edges changed (the 3 x 3 block around each cell)."""
    ha = 0.5 * alpha
    set_cells(cells, values, ok, cval, passable, nbr, H, W, corner_cutting)
    for i in range(cells.shape[0]):
        if state[0] + 10 > hk1.shape[0]:
            return False  # the caller grows the heap and applies all changes again
        r = cells[i] // W
        c = cells[i] - r * W
        for rr in range(max(r - 1, 0), min(r + 2, H)):
            for cc in range(max(c - 1, 0), min(c + 2, W)):
                u = rr * W + cc
                if u != goal:
                    rhs[u] = _best_rhs(u, cval, nbr, offs, steps, ha, beta, g)
                if not _queue(u, g, rhs, key1, key2, inopen, hk1, hk2, hv, state, start, W, km):
                    return False
    return True


@njit(cache=True, nogil=True)
def extract_path(cval, nbr, offs, steps, alpha, beta, start, goal, g, n_max):  # pragma: no cover
    """Greedy descent on g from start to goal; empty if it gets stuck."""
    ha = 0.5 * alpha
    out = np.empty(n_max, dtype=np.int64)
    v = start
    k = 0
    out[k] = v
    k += 1
    while v != goal:
        if k >= n_max:
            return out[:0]
        best = np.inf
        nxt = -1
        m = nbr[v]
        for d in range(8):
            if (m >> d) & 1:
                s = v + offs[d]
                x = _w(cval, steps, ha, beta, v, s, d) + g[s]
                if x < best:
                    best = x
                    nxt = s
        if nxt < 0 or best == np.inf:
            return out[:0]
        v = nxt
        out[k] = v
        k += 1
    return out[:k]


@njit(cache=True, nogil=True)
def requeue(idx, g, rhs, key1, key2, inopen, hk1, hk2, hv, state, start, W, km):  # pragma: no cover
    """Queue the cells ``idx`` with their current keys into an empty heap."""
    for i in range(idx.shape[0]):
        _queue(idx[i], g, rhs, key1, key2, inopen, hk1, hk2, hv, state, start, W, km)
