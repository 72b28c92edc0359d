"""Compiled kernels of the coordination: the coarse-cell disc test, the lifelong PIBT
steps without rotations, and the per-tick progress / release pass of the action
dependency graph. Arrays and scalars only; the public modules validate and allocate.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from planners.mapf._kernels.pibt import order_of, pibt, update_priorities


# --------------------------------------------------------------------------- coarse grid
@njit(cache=True, nogil=True)
def coarse_free(blocked, res, ox, oy, cx0, cy0, size, radius, out):  # pragma: no cover
    """``out[i, j]``: no blocked fine cell, and no point off the fine grid, lies within
    ``radius`` [m] of coarse cell ``(i, j)``'s closed square ``[cx0 + j s, cx0 + (j+1) s]
    x [cy0 + i s, cy0 + (i+1) s]`` (a disc of ``radius`` anywhere in it touches nothing)."""
    h, w = blocked.shape
    gx1 = ox + w * res
    gy1 = oy + h * res
    rows, cols = out.shape
    for i in range(rows):
        y0 = cy0 + i * size
        y1 = y0 + size
        for j in range(cols):
            x0 = cx0 + j * size
            x1 = x0 + size
            if x0 - radius < ox or y0 - radius < oy or x1 + radius > gx1 or \
                    y1 + radius > gy1:
                out[i, j] = False
                continue
            c_lo = max(math.floor((x0 - radius - ox) / res) - 1, 0)
            c_hi = min(math.floor((x1 + radius - ox) / res) + 1, w - 1)
            r_lo = max(math.floor((y0 - radius - oy) / res) - 1, 0)
            r_hi = min(math.floor((y1 + radius - oy) / res) + 1, h - 1)
            ok = True
            r2 = radius * radius
            for r in range(r_lo, r_hi + 1):
                fy0 = oy + r * res
                dy = max(0.0, fy0 - y1, y0 - (fy0 + res))
                if dy * dy > r2:
                    continue
                for c in range(c_lo, c_hi + 1):
                    if not blocked[r, c]:
                        continue
                    fx0 = ox + c * res
                    dx = max(0.0, fx0 - x1, x0 - (fx0 + res))
                    if dx * dx + dy * dy <= r2:
                        ok = False
                        break
                if not ok:
                    break
            out[i, j] = ok


# ------------------------------------------------------------------------------ planning
@njit(cache=True, nogil=True)
def find_rotations(q_from, q_to, occ_now, nxt, mark, heads):  # pragma: no cover
    """The rotations of a step: cycles of agents that each move into the cell the next
    one leaves. Each agent moves into at most one occupied cell and at most one agent
    moves into each cell, so "moves into the cell of" (``nxt[a]``, -1: a free cell or
    waiting) is a functional graph of paths and cycles. One member of every cycle is
    written to ``heads``; returns how many cycles. ``nxt`` (N,) int32 and ``mark`` (N,)
    int8 are scratch (``nxt`` stays valid for walking the cycles)."""
    n = q_from.shape[0]
    for a in range(n):
        nxt[a] = occ_now[q_to[a]] if q_to[a] != q_from[a] else -1
        mark[a] = 0  # 0 unvisited, 1 on the current walk, 2 done
    found = 0
    for s in range(n):
        a = s
        while a >= 0 and mark[a] == 0:
            mark[a] = 1
            a = nxt[a]
        if a >= 0 and mark[a] == 1:  # the walk closed a cycle through a
            heads[found] = a
            found += 1
        a = s
        while a >= 0 and mark[a] == 1:
            mark[a] = 2
            a = nxt[a]
    return found


@njit(cache=True, nogil=True)
def cancel_rotations(q_from, q_to, occ_now, occ_next, nxt, mark, heads):  # pragma: no cover
    """Make every agent of a rotation wait; ``occ_next`` (cell -> agent) is kept
    consistent. No other agent moves into a member's cell (its predecessor in the cycle
    does), so nobody else has to wait. Returns the number of agents made to wait."""
    changed = 0
    for k in range(find_rotations(q_from, q_to, occ_now, nxt, mark, heads)):
        a = heads[k]
        b = a
        while True:
            nb = nxt[b]
            q_to[b] = q_from[b]
            occ_next[q_from[b]] = b
            changed += 1
            b = nb
            if b == a:
                break
    return changed


@njit(cache=True, nogil=True)
def rotation_blocks(q_from, q_to, occ_now, prio, nxt, mark, heads, blocks):  # pragma: no cover
    """For every rotation of the step, the cell its lowest-priority member moves into,
    written to ``blocks``; returns how many."""
    found = find_rotations(q_from, q_to, occ_now, nxt, mark, heads)
    for k in range(found):
        a = heads[k]
        low = a
        b = nxt[a]
        while b != a:
            if prio[b] < prio[low]:
                low = b
            b = nxt[b]
        blocks[k] = q_to[low]
    return found


@njit(cache=True, nogil=True)
def plan_steps(n_steps, nbr, deg, dist, goal_v, conf, prio, rng, swap, out,
               occ_now, occ_next, q_to, cand, ckey, nxt, mark, heads, blocks,
               attempts, budget, closed, is_closed, blocked):  # pragma: no cover
    """``n_steps`` lifelong PIBT steps from ``conf`` (advanced in place) towards
    ``goal_v``, without rotations; ``out[k]`` is the configuration after step ``k``.
    ``prio`` (PIBT's dynamic priorities) is carried over between calls.

    ``budget`` (N,) int32: the moves robot ``i`` may still be given (decremented in
    place); a robot without any stays put, an obstacle the others plan around (it is
    never pushed: its next cell is taken before PIBT runs).

    ``closed`` (int32 cells, ``is_closed`` the (V,) mask of them): no robot may enter
    one (where a person or a forklift drives next). The robots standing on one choose
    their moves first, before the cells are closed, so that they can leave through
    closed cells (their rows lead out: see ``MAPFCoordinator``).

    A step whose PIBT configuration holds a rotation is redone with the cell that the
    rotation's lowest-priority member moved into closed for that step (up to
    ``attempts`` times; ``blocks`` (V,) int32 scratch collects the closed cells); what
    remains is cancelled by :func:`cancel_rotations`. ``heads`` (N,) int32 is scratch.

    ``blocked`` (int32 cells): where an agent's body is now; nobody may enter one, not
    even a robot leaving a closed cell (a robot standing on one may stay).
    Returns ``(redone, cancelled)``.
    """
    n = conf.shape[0]
    cancelled = 0
    redone = 0
    for k in range(n_steps):
        for i in range(n):
            occ_now[conf[i]] = i
        n_blocks = 0
        for attempt in range(attempts + 1):
            for j in range(n_blocks):
                occ_next[blocks[j]] = n  # closed: no agent may end the step there
            for i in range(n):
                q_to[i] = -1
            for i in range(n):
                if budget[i] <= 0:
                    q_to[i] = conf[i]
                    occ_next[conf[i]] = i
            for j in range(blocked.shape[0]):
                if occ_now[blocked[j]] < 0 and occ_next[blocked[j]] < 0:
                    occ_next[blocked[j]] = n
            order = order_of(prio)
            if closed.shape[0]:
                for kk in range(n):  # those on closed cells first, which may cross them
                    i = order[kk]
                    if q_to[i] < 0 and is_closed[conf[i]]:
                        pibt(i, nbr, deg, dist, goal_v, occ_now, occ_next, conf, q_to,
                             cand, ckey, rng, swap)
                for j in range(closed.shape[0]):
                    if occ_next[closed[j]] < 0:
                        occ_next[closed[j]] = n
            for kk in range(n):
                i = order[kk]
                if q_to[i] < 0:
                    pibt(i, nbr, deg, dist, goal_v, occ_now, occ_next, conf, q_to, cand,
                         ckey, rng, swap)
            found = rotation_blocks(conf, q_to, occ_now, prio, nxt, mark, heads,
                                    blocks[n_blocks:])
            if found == 0 or attempt == attempts or n_blocks + found + n > blocks.shape[0]:
                break
            redone += 1
            for i in range(n):
                occ_next[q_to[i]] = -1
            for j in range(n_blocks):
                occ_next[blocks[j]] = -1
            for j in range(blocked.shape[0]):
                if occ_next[blocked[j]] == n:
                    occ_next[blocked[j]] = -1
            for j in range(closed.shape[0]):
                occ_next[closed[j]] = -1
            n_blocks += found
        for j in range(n_blocks):
            if occ_next[blocks[j]] == n:
                occ_next[blocks[j]] = -1
        for j in range(closed.shape[0]):
            if occ_next[closed[j]] == n:
                occ_next[closed[j]] = -1
        for j in range(blocked.shape[0]):
            if occ_next[blocked[j]] == n:
                occ_next[blocked[j]] = -1
        cancelled += cancel_rotations(conf, q_to, occ_now, occ_next, nxt, mark, heads)
        for i in range(n):
            occ_now[conf[i]] = -1
            occ_next[q_to[i]] = -1
        for j in range(n_blocks):
            occ_next[blocks[j]] = -1
        for i in range(n):
            if q_to[i] != conf[i]:
                budget[i] -= 1
            conf[i] = q_to[i]
            out[k, i] = q_to[i]
        update_priorities(dist, conf, prio, prio)
    return redone, cancelled


@njit(cache=True, nogil=True)
def count_pending(cur, v_next_robot, cap, out):  # pragma: no cover - compiled
    """``out[i]``: robot ``i``'s planned visits after its current one ``cur[i]`` (along
    its chain ``v_next_robot``), counted up to ``cap``."""
    for i in range(cur.shape[0]):
        k = 0
        v = v_next_robot[cur[i]]
        while v >= 0 and k < cap:
            k += 1
            v = v_next_robot[v]
        out[i] = k


# ----------------------------------------------------------------- dependency graph pass
@njit(cache=True, nogil=True, inline="always")
def _seg_dist2(px, py, ax, ay, bx, by):  # pragma: no cover - compiled
    dx = bx - ax
    dy = by - ay
    ll = dx * dx + dy * dy
    t = 0.0
    if ll > 0.0:
        t = ((px - ax) * dx + (py - ay) * dy) / ll
        t = min(1.0, max(0.0, t))
    ex = ax + t * dx - px
    ey = ay + t * dy - py
    return ex * ex + ey * ey


@njit(cache=True, nogil=True)
def track_and_release(pos, tol, centres, v_cell, v_robot, v_next_robot, v_next_cell,
                      q_head, q_tail, cur, rel, free_stack, n_free, chain, off_track,
                      waiting_for, ahead):  # pragma: no cover - compiled
    """One tick of the action dependency graph.

    1. Progress: robot ``i``'s released polyline is the centres of its visits ``cur[i]``
       .. ``rel[i]`` (linked by ``v_next_robot``). It has reached the furthest visit ``j``
       with ``dist(pos[i], polyline[j:]) <= tol``; the visits before it are complete and
       leave their cells' queues (``q_head``), their slots return to ``free_stack``.
       A robot within ``tol`` of no part of its polyline keeps its progress and is
       flagged in ``off_track``.
    2. Release: a robot's next planned visit is released (``rel`` advances) while it is
       the head of its cell's queue (every visit of that cell planned before it is
       done) and the robot has fewer than ``ahead`` released visits after ``cur``.

    ``chain`` is (K,) int32 scratch (K >= the longest released polyline). Returns the
    new number of free slots; ``waiting_for[i]`` is the robot holding the cell robot
    ``i`` waits for (-1: none).
    """
    n = cur.shape[0]
    tol2 = tol * tol
    for i in range(n):
        px = pos[i, 0]
        py = pos[i, 1]
        k = 0
        v = cur[i]
        while True:
            chain[k] = v
            k += 1
            if v == rel[i]:
                break
            v = v_next_robot[v]
        # furthest j with dist(p, polyline[j:]) <= tol (suffix minimum from the end)
        best = -1
        c = v_cell[chain[k - 1]]
        if (centres[c, 0] - px) ** 2 + (centres[c, 1] - py) ** 2 <= tol2:
            best = k - 1
        else:
            for j in range(k - 2, -1, -1):
                a = v_cell[chain[j]]
                b = v_cell[chain[j + 1]]
                if _seg_dist2(px, py, centres[a, 0], centres[a, 1], centres[b, 0],
                              centres[b, 1]) <= tol2:
                    # within tol of segment j: of polyline[j:]; also of polyline[j+1:]
                    # when within tol of centre j+1 (the segment's end)
                    if (centres[b, 0] - px) ** 2 + (centres[b, 1] - py) ** 2 <= tol2:
                        best = j + 1
                    else:
                        best = j
                    break
        off_track[i] = best < 0
        for j in range(max(best, 0)):
            w = chain[j]
            c = v_cell[w]
            # a released visit is the head of its cell's queue until it completes
            q_head[c] = v_next_cell[w]
            if v_next_cell[w] < 0:
                q_tail[c] = -1
            free_stack[n_free] = w
            n_free += 1
        if best > 0:
            cur[i] = chain[best]
    for i in range(n):
        waiting_for[i] = -1
        held = 0  # released visits after cur
        v = cur[i]
        while v != rel[i]:
            v = v_next_robot[v]
            held += 1
        while held < ahead:
            nx = v_next_robot[rel[i]]
            if nx < 0:
                break
            c = v_cell[nx]
            if q_head[c] == nx:
                rel[i] = nx
                held += 1
            else:
                w = v_robot[q_head[c]]
                waiting_for[i] = w if w != i else -1  # i: its own earlier visit there
                break
    return n_free


@njit(cache=True, nogil=True)
def append_steps(configs, t0, v_cell, v_robot, v_time, v_next_robot, v_next_cell,
                 q_head, q_tail, last, free_stack, n_free):  # pragma: no cover - compiled
    """Append planned configurations ``configs`` (steps ``t0 + 1 ..``) to the graph: a
    visit for every robot that changes cell, at the tail of that cell's queue and of the
    robot's own chain. Returns the new number of free slots, or -1 if the pool ran out
    (the caller grows it and retries from the same state: nothing is changed then)."""
    n_moves = 0
    steps, n = configs.shape
    for k in range(steps):
        for i in range(n):
            prev = v_cell[last[i]] if k == 0 else configs[k - 1, i]
            if configs[k, i] != prev:
                n_moves += 1
    if n_moves > n_free:
        return -1
    for k in range(steps):
        for i in range(n):
            c = configs[k, i]
            if c == v_cell[last[i]]:
                continue
            n_free -= 1
            w = free_stack[n_free]
            v_cell[w] = c
            v_robot[w] = i
            v_time[w] = t0 + 1 + k
            v_next_robot[w] = -1
            v_next_cell[w] = -1
            v_next_robot[last[i]] = w
            last[i] = w
            if q_tail[c] < 0:
                q_head[c] = w
            else:
                v_next_cell[q_tail[c]] = w
            q_tail[c] = w
    return n_free


@njit(cache=True, nogil=True)
def collect_chains(cur, rel, v_next_robot, v_cell, scratch):  # pragma: no cover
    """The cells of every robot's released polyline, concatenated: ``(cells, ends)``
    with robot ``i``'s cells ``cells[ends[i-1]:ends[i]]``."""
    n = cur.shape[0]
    ends = np.empty(n, np.int64)
    k = 0
    for i in range(n):
        v = cur[i]
        while True:
            scratch[k] = v_cell[v]
            k += 1
            if v == rel[i]:
                break
            v = v_next_robot[v]
        ends[i] = k
    return scratch[:k].copy(), ends


@njit(cache=True, nogil=True)
def drop_unreleased(cur, rel, last, v_cell, v_next_robot, v_next_cell, q_head, q_tail,
                    free_stack, n_free):  # pragma: no cover - compiled
    """Forget every visit that is not released yet (the plan is made again from the
    released ends ``rel``). Their slots return to ``free_stack``; each robot's chain
    ends at ``rel`` again (``last``). A cell then queues only its released visit, which
    is its queue's head (a cell has at most one released visit that is not done), so
    the queues are rebuilt from the released chains ``cur .. rel``. Returns the new
    number of free slots."""
    n = cur.shape[0]
    for i in range(n):
        v = v_next_robot[rel[i]]
        while v >= 0:
            nx = v_next_robot[v]
            c = v_cell[v]
            q_head[c] = -1
            q_tail[c] = -1
            v_next_robot[v] = -1
            v_next_cell[v] = -1
            free_stack[n_free] = v
            n_free += 1
            v = nx
        v_next_robot[rel[i]] = -1
        last[i] = rel[i]
    for i in range(n):
        v = cur[i]
        while True:
            c = v_cell[v]
            q_head[c] = v
            q_tail[c] = v
            v_next_cell[v] = -1
            if v == rel[i]:
                break
            v = v_next_robot[v]
    return n_free


@njit(cache=True, nogil=True)
def capsule_cells(centres, caps, k, clearance, out):  # pragma: no cover - compiled
    """``out[v]``: cell centre ``v`` lies within ``radius + clearance`` of one of the
    first ``k`` capsules ``caps[j] = (x0, y0, x1, y1, radius)``; returns how many."""
    out[:] = False
    m = 0
    for j in range(k):
        ax = caps[j, 0]
        ay = caps[j, 1]
        bx = caps[j, 2]
        by = caps[j, 3]
        lim = caps[j, 4] + clearance
        lim2 = lim * lim
        x_lo = min(ax, bx) - lim
        x_hi = max(ax, bx) + lim
        y_lo = min(ay, by) - lim
        y_hi = max(ay, by) + lim
        for v in range(centres.shape[0]):
            px = centres[v, 0]
            py = centres[v, 1]
            if out[v] or px < x_lo or px > x_hi or py < y_lo or py > y_hi:
                continue
            if _seg_dist2(px, py, ax, ay, bx, by) < lim2:
                out[v] = True
                m += 1
    return m


@njit(cache=True, nogil=True)
def rect_cells(centres, rects, k, clearance, out):  # pragma: no cover - compiled
    """``out[v]``: cell centre ``v`` lies within ``clearance`` of one of the first ``k``
    rectangles ``rects[j] = (x, y, heading, half_length, half_width)``; returns how
    many."""
    out[:] = False
    m = 0
    for j in range(k):
        cx = rects[j, 0]
        cy = rects[j, 1]
        c = math.cos(rects[j, 2])
        s = math.sin(rects[j, 2])
        hl = rects[j, 3]
        hw = rects[j, 4]
        lim = math.hypot(hl, hw) + clearance
        for v in range(centres.shape[0]):
            dx = centres[v, 0] - cx
            dy = centres[v, 1] - cy
            if out[v] or abs(dx) > lim or abs(dy) > lim:
                continue
            qx = max(abs(c * dx + s * dy) - hl, 0.0)
            qy = max(abs(-s * dx + c * dy) - hw, 0.0)
            # (a robot passing at exactly the tolerance is clear: not a rounding's call)
            if math.sqrt(qx * qx + qy * qy) < clearance - 1e-9:
                out[v] = True
                m += 1
    return m


@njit(cache=True, nogil=True)
def recall_released(pos, tol, centres, robots, closed, blocked, may_swap, cur, rel, last,
                    v_cell, v_next_robot, q_head, q_tail, free_stack,
                    n_free):  # pragma: no cover - compiled
    """Take back the released visits of each robot ``i`` with ``robots[i]`` (at rest)
    that it has not entered, when one of them is in a ``closed`` cell: it keeps its
    current visit, and the next one if its centre ``pos[i]`` is farther than ``tol``
    from the current cell's centre (it is then within ``tol`` of the segment between
    them, in both cells). When that next cell is closed and ``may_swap[i]``, or it is
    ``blocked`` (an agent's body is there), the two visits swap places: the robot drives
    back to the current cell's centre (it holds both cells meanwhile); never back into
    a blocked cell (N = 10, 10 people, seed 1015: a robot between two cells was sent
    back towards a forklift that had stopped on the first one). Called right after
    :func:`drop_unreleased`, so the visits taken back are alone in their cells' queues
    (and each chain ends at ``rel``). Returns ``(new number of free slots, robots
    changed)``."""
    n = cur.shape[0]
    changed = 0
    for i in range(n):
        if not robots[i] or cur[i] == rel[i]:
            continue
        keep = cur[i]
        c = v_cell[keep]
        if (centres[c, 0] - pos[i, 0]) ** 2 + (centres[c, 1] - pos[i, 1]) ** 2 > tol * tol:
            keep = v_next_robot[keep]
        hit = False
        v = keep
        while v >= 0:
            if closed[v_cell[v]] and v != cur[i]:
                hit = True
                break
            v = v_next_robot[v]
        if not hit:
            continue
        v = v_next_robot[keep]
        while v >= 0:
            nx = v_next_robot[v]
            c = v_cell[v]
            q_head[c] = -1
            q_tail[c] = -1
            v_next_robot[v] = -1
            free_stack[n_free] = v
            n_free += 1
            v = nx
        v_next_robot[keep] = -1
        rel[i] = keep
        last[i] = keep
        back = blocked[v_cell[keep]] or (closed[v_cell[keep]] and may_swap[i])
        if keep != cur[i] and back and not blocked[v_cell[cur[i]]]:
            # back to the current cell (once: may_swap is cleared, and set again when
            # the robot completes a visit; else, with both cells closed, it would turn
            # back and forth between the two)
            may_swap[i] = False
            a = cur[i]
            v_next_robot[keep] = a
            v_next_robot[a] = -1
            cur[i] = keep
            rel[i] = a
            last[i] = a
        changed += 1
    return n_free, changed


@njit(cache=True, nogil=True)
def escape_row(nbr, deg, is_closed, is_blocked, dist, src, queue):  # pragma: no cover
    """``dist[v]``: steps from cell ``v`` to the nearest cell that is not closed (a BFS
    from all of them at once, never through a cell of ``is_blocked``; from a blocked cell,
    where a robot may stand, one step more than from its best neighbour that is not
    blocked); ``src[v]``: that cell (-1: none reachable). ``queue`` (V,) int32 scratch.
    (N = 10 with people, seed 1004: a robot on a blocked cell had no way out at all, and
    stood beside a forklift that could not turn while it was there.)"""
    n_v = nbr.shape[0]
    head = 0
    tail = 0
    for v in range(n_v):
        if is_closed[v] or is_blocked[v]:
            dist[v] = -1
            src[v] = -1
        else:
            dist[v] = 0
            src[v] = v
            queue[tail] = v
            tail += 1
    while head < tail:
        v = queue[head]
        head += 1
        for k in range(deg[v]):
            u = nbr[v, k]
            if dist[u] < 0 and not is_blocked[u]:
                dist[u] = dist[v] + 1
                src[u] = src[v]
                queue[tail] = u
                tail += 1
    for v in range(n_v):
        if is_blocked[v]:
            for k in range(deg[v]):
                u = nbr[v, k]
                if not is_blocked[u] and dist[u] >= 0 and (dist[v] < 0 or
                                                           dist[u] + 1 < dist[v]):
                    dist[v] = dist[u] + 1
                    src[v] = src[u]
