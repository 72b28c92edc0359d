"""PIBT: priority inheritance with backtracking (Okumura et al., AIJ 2022), one step at a
time, and the plain PIBT solver that repeats it until every agent is on its goal.

The step is also LaCAM's configuration generator: agents whose next vertex is already
fixed (``q_to[i] >= 0``, a LaCAM constraint) are never asked to move.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .clock import now, rand_float

# Compiled callers elsewhere (the fleet's lifelong coordinator) call these from their own
# kernels, which numba needs as direct references: they are this module's public face.
__all__ = ["initial_priorities", "order_of", "pibt", "pibt_solve", "update_priorities"]


@njit(cache=True, nogil=True)
def _pinned(w, deg, occ_now, goal_v):  # pragma: no cover - compiled
    """A dead end with an agent resting on its goal: a swap cannot use it."""
    a = occ_now[w]
    return deg[w] == 1 and a >= 0 and goal_v[a] == w


@njit(cache=True, nogil=True)
def _corridor_step(vp, vl, nbr, deg, occ_now, goal_v):  # pragma: no cover - compiled
    """Seen from ``vl`` with ``vp`` behind: the number of ways on (pinned dead ends and
    ``vp`` excluded) and one of them."""
    n = deg[vl]
    nxt = -1
    for k in range(deg[vl]):
        w = nbr[vl, k]
        if w == vp or _pinned(w, deg, occ_now, goal_v):
            n -= 1
        else:
            nxt = w
    return n, nxt


@njit(cache=True, nogil=True)
def _swap_required(pusher, puller, vp, vl, nbr, deg, dist, occ_now, goal_v):  # pragma: no cover
    """Would ``pusher`` (on ``vp``) and ``puller`` (on ``vl``) have to swap? Walk the
    corridor ahead of the pusher while it approaches its goal; a branch ends the need."""
    while dist[pusher, vl] < dist[pusher, vp]:
        n, nxt = _corridor_step(vp, vl, nbr, deg, occ_now, goal_v)
        if n >= 2:
            return False
        if n <= 0:
            break
        vp = vl
        vl = nxt
    return dist[puller, vp] < dist[puller, vl] and (
        dist[pusher, vp] == 0 or dist[pusher, vl] < dist[pusher, vp])


@njit(cache=True, nogil=True)
def _swap_possible(vp0, vl0, nbr, deg, occ_now, goal_v):  # pragma: no cover - compiled
    """Can the puller (on ``vl0``) back away from ``vp0`` to a branch where the two pass?"""
    vp = vp0
    vl = vl0
    while vl != vp0:
        n, nxt = _corridor_step(vp, vl, nbr, deg, occ_now, goal_v)
        if n >= 2:
            return True
        if n <= 0:
            return False
        vp = vl
        vl = nxt
    return False


@njit(cache=True, nogil=True)
def _swap_partner(i, v, u0, nbr, deg, dist, occ_now, q_to, goal_v):  # pragma: no cover
    """The agent ``i`` should swap with to get past it towards ``u0`` (-1: none)."""
    aj = occ_now[u0]
    if aj >= 0 and q_to[aj] < 0 and _swap_required(i, aj, v, u0, nbr, deg, dist, occ_now,
                                                    goal_v) \
            and _swap_possible(u0, v, nbr, deg, occ_now, goal_v):
        return aj
    for k in range(deg[v]):
        w = nbr[v, k]
        ak = occ_now[w]
        if ak < 0 or w == u0:
            continue
        if _swap_required(ak, i, v, u0, nbr, deg, dist, occ_now, goal_v) and _swap_possible(
                u0, v, nbr, deg, occ_now, goal_v):
            return ak
    return -1


@njit(cache=True, nogil=True)
def pibt(i, nbr, deg, dist, goal_v, occ_now, occ_next, q_from, q_to, cand, ckey, rng,
         swap):  # pragma: no cover - compiled
    """Choose agent ``i``'s next vertex, pushing lower-priority agents out of the way.

    ``occ_now[v]`` / ``occ_next[v]``: the agent on ``v`` now / next (-1: none). ``cand`` and
    ``ckey`` are ``(N, 5)`` scratch rows. Returns False when ``i`` had to stay put without
    having secured a move (its caller then tries its next candidate).

    With ``swap`` it adds the swap operation of LaCAM3 (Okumura, "Engineering LaCAM*",
    AAMAS 2024): when ``i`` and an agent ahead of it in a corridor must pass each other,
    ``i`` backs away (its candidates reversed) and pulls the other along behind it.
    """
    v = q_from[i]
    k_n = deg[v] + 1
    for k in range(deg[v]):
        u = nbr[v, k]
        cand[i, k] = u
        ckey[i, k] = dist[i, u] + rand_float(rng)
    cand[i, k_n - 1] = v
    ckey[i, k_n - 1] = dist[i, v] + rand_float(rng)
    # insertion sort: closest to the goal first, random ties
    for a in range(1, k_n):
        kk = ckey[i, a]
        cu = cand[i, a]
        b = a - 1
        while b >= 0 and ckey[i, b] > kk:
            ckey[i, b + 1] = ckey[i, b]
            cand[i, b + 1] = cand[i, b]
            b -= 1
        ckey[i, b + 1] = kk
        cand[i, b + 1] = cu
    partner = -1
    if swap and cand[i, 0] != v:
        partner = _swap_partner(i, v, cand[i, 0], nbr, deg, dist, occ_now, q_to, goal_v)
        if partner >= 0:
            for a in range(k_n // 2):
                tmp = cand[i, a]
                cand[i, a] = cand[i, k_n - 1 - a]
                cand[i, k_n - 1 - a] = tmp
    for k in range(k_n):
        u = cand[i, k]
        if occ_next[u] >= 0:  # vertex conflict
            continue
        ak = occ_now[u]
        if ak >= 0 and q_to[ak] == v:  # swap conflict
            continue
        occ_next[u] = i
        q_to[i] = u
        if ak >= 0 and u != v and q_to[ak] < 0:
            if not pibt(ak, nbr, deg, dist, goal_v, occ_now, occ_next, q_from, q_to, cand,
                        ckey, rng, swap):
                continue
        if k == 0 and partner >= 0 and q_to[partner] < 0 and occ_next[v] < 0:
            q_to[partner] = v
            occ_next[v] = partner
        return True
    occ_next[v] = i
    q_to[i] = v
    return False


@njit(cache=True, nogil=True)
def update_priorities(dist, conf, prio_in, prio_out):  # pragma: no cover - compiled
    """PIBT's dynamic priorities: +1 while off the goal, back to the fractional part on it."""
    for i in range(conf.shape[0]):
        if dist[i, conf[i]] != 0:
            prio_out[i] = prio_in[i] + 1.0
        else:
            prio_out[i] = prio_in[i] - np.floor(prio_in[i])


@njit(cache=True, nogil=True)
def initial_priorities(dist, conf, prio):  # pragma: no cover - compiled
    """Agents far from their goals first: ``dist / N`` (in [0, 1) before the first step)."""
    n = conf.shape[0]
    for i in range(n):
        prio[i] = dist[i, conf[i]] / (n * (1.0 + dist.shape[1]))


@njit(cache=True, nogil=True)
def order_of(prio):  # pragma: no cover - compiled
    """Agents by decreasing priority (stable)."""
    return np.argsort(-prio, kind="mergesort").astype(np.int32)


@njit(cache=True, nogil=True)
def pibt_solve(  # pragma: no cover - compiled
    nbr, deg, dist, start_v, goal_v, max_steps, time_limit, swap, rng
):
    """Plain PIBT from ``start_v`` until every agent is on its goal.

    Returns ``(status, configs)``: status 0 solved, 1 time limit, 2 step limit;
    ``configs`` is ``(T, N)`` (the configurations visited, the last one the goals when
    solved).
    """
    t0 = now()
    n = start_v.shape[0]
    n_v = nbr.shape[0]
    occ_now = np.full(n_v, -1, np.int32)
    occ_next = np.full(n_v, -1, np.int32)
    cand = np.empty((n, 5), np.int32)
    ckey = np.empty((n, 5), np.float64)
    cap = 256
    hist = np.empty((cap, n), np.int32)
    hist[0] = start_v
    t = 0
    prio = np.empty(n, np.float64)
    initial_priorities(dist, start_v, prio)
    q_to = np.full(n, -1, np.int32)
    status = 2
    while True:
        q_from = hist[t]
        done = True
        for i in range(n):
            if q_from[i] != goal_v[i]:
                done = False
                break
        if done:
            status = 0
            break
        if t >= max_steps:
            status = 2
            break
        if (t & 7) == 0 and now() - t0 > time_limit:
            status = 1
            break
        for i in range(n):
            occ_now[q_from[i]] = i
            q_to[i] = -1
        order = order_of(prio)
        for k in range(n):
            i = order[k]
            if q_to[i] < 0:
                pibt(i, nbr, deg, dist, goal_v, occ_now, occ_next, q_from, q_to, cand, ckey,
                     rng, swap)
        for i in range(n):
            occ_now[q_from[i]] = -1
            occ_next[q_to[i]] = -1
        if t + 1 >= cap:
            cap *= 2
            bigger = np.empty((cap, n), np.int32)
            bigger[: t + 1] = hist[: t + 1]
            hist = bigger
        hist[t + 1] = q_to
        update_priorities(dist, q_to, prio, prio)
        t += 1
    return status, hist[: t + 1].copy()
