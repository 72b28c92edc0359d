"""Compiled kernels of the fleet (private; numba only).

One fleet step is one call of :func:`fleet_step`: the moving agents move, every robot
integrates its unicycle, contacts (shelf, agent, robot-robot) are resolved, every robot is
projected on its own reference path and observed (the single-robot observation from
:func:`mlb_nav_env._kernels.observe`, its lidar then also seeing the other robots as
discs, plus the nearest robots, the task phase and the hold flag).

Contact model: a robot whose move would overlap a shelf, an agent or another robot does
not make that move (it stays where it was, at rest) and is stopped for ``FP_PAUSE``
seconds; the contact is counted. Poses at the start of a step never overlap, so a reverted
robot never overlaps anything either.

Robot rows reuse the single robot's state slots ``S_*`` of :mod:`mlb_nav_env._kernels`
and add the ones below.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from mlb_nav_env import _agent_kernels as AK
from mlb_nav_env import _kernels as K
from mlb_nav_env._kernels import agents as AKM
from mlb_nav_env._kernels.robot import _put_vector

# Extra slots of a robot's state row (after the single robot's K.N_STATE slots).
FS_PAUSE = K.N_STATE  # [s] left of the stop after a contact
FS_ROBOT_HIT = K.N_STATE + 1  # 1 + index of the robot it touched this step, 0 for none
FS_SHELF_HIT = K.N_STATE + 2  # 1 when it touched a shelf this step
FS_VX = K.N_STATE + 3  # [m/s] world velocity after the step
FS_VY = K.N_STATE + 4
N_FSTATE = K.N_STATE + 5

# Slots of the fleet parameter vector.
FP_PAUSE = 0  # [s] a robot stops this long after a contact
FP_NEIGHBOURS = 1  # k nearest robots observed
FP_NEIGH_RANGE = 2  # [m] relative positions normaliser
FP_PHASES = 3  # number of task phases (one-hot width)
N_FPARAMS = 4

# Contact codes (per robot, per step).
NO_CONTACT = 0
SHELF = 1
AGENT = 2
ROBOT = 3

NEIGHBOUR_WIDTH = 5  # present, dx, dy, dvx, dvy (robot frame)
# The agents kernel's own tests of "about to drive" and "in its lane" (its private
# _ALIGNED and _SIDE_MARGIN), to pick the robot an agent sees.
_AGENT_ALIGNED = AKM._ALIGNED
_AGENT_SIDE = AKM._SIDE_MARGIN
_AGENT_TURN_MARGIN = AKM._TURN_MARGIN


@njit(cache=True, nogil=True)
def overlapping_pairs(xy, radius, out):  # pragma: no cover - compiled
    """Write the pairs (i < j) of discs of ``radius`` at ``xy`` (N, 2) that overlap
    (centre distance < 2 radius) into ``out`` (at least N (N - 1) / 2 rows); returns
    their count."""
    n = xy.shape[0]
    lim = 4.0 * radius * radius
    m = 0
    for i in range(n):
        for j in range(i + 1, n):
            dx = xy[i, 0] - xy[j, 0]
            dy = xy[i, 1] - xy[j, 1]
            if dx * dx + dy * dy < lim:
                out[m, 0] = i
                out[m, 1] = j
                m += 1
    return m


@njit(cache=True, nogil=True)
def _integrate(st, a0, a1, rev, pr):  # pragma: no cover - compiled
    """The single robot's unicycle over one period: (x, y, theta, v, w) after it."""
    dt = pr[K.P_DT]
    v_cmd = 0.5 * (a0 + 1.0) * pr[K.P_VMAX] - rev
    w_cmd = a1 * pr[K.P_WMAX]
    dv_max = pr[K.P_ACC] * dt
    dw_max = pr[K.P_ANG_ACC] * dt
    v = st[K.S_V] + min(max(v_cmd - st[K.S_V], -dv_max), dv_max)
    w = st[K.S_W] + min(max(w_cmd - st[K.S_W], -dw_max), dw_max)
    th = st[K.S_THETA]
    th1 = th + w * dt
    if abs(w) > 1e-9:
        x = st[K.S_X] + v / w * (math.sin(th1) - math.sin(th))
        y = st[K.S_Y] - v / w * (math.cos(th1) - math.cos(th))
    else:
        x = st[K.S_X] + v * dt * math.cos(th)
        y = st[K.S_Y] + v * dt * math.sin(th)
    if th1 > math.pi:
        th1 -= 2.0 * math.pi
    elif th1 <= -math.pi:
        th1 += 2.0 * math.pi
    return x, y, th1, v, w


@njit(cache=True, nogil=True)
def _agent_way(a, rpts):  # pragma: no cover - compiled
    """The segment an agent drives next, as :func:`AK.move_agents` takes it: ``(x0, y0,
    x1, y1, seg, nxt)`` (``seg``/``nxt`` wrapped at the ends of its closed route)."""
    seg = int(a[AK.A_SEG])
    way = int(a[AK.A_DIR])
    if way > 0 and seg >= int(a[AK.A_ROUTE_END]):
        seg = int(a[AK.A_ROUTE_START])
    elif way < 0 and seg <= int(a[AK.A_ROUTE_START]):
        seg = int(a[AK.A_ROUTE_END])
    nxt = seg + way
    return rpts[seg, 0], rpts[seg, 1], rpts[nxt, 0], rpts[nxt, 1], seg, nxt


@njit(cache=True, nogil=True)
def _move_agents(agents, rpts, rpause, st, radius, dt):  # pragma: no cover - compiled
    """Each agent moves seeing one robot (where the robots were): the nearest robot in
    its lane ahead when it is about to drive (so that it stops for that one, not for a
    nearer robot beside it), else the nearest robot (a forklift does not turn while a
    robot is within reach of its corners)."""
    n = st.shape[0]
    for i in range(agents.shape[0]):
        a = agents[i]
        best = math.inf
        bx = 1e9
        by = 1e9
        for r in range(n):
            d = math.hypot(st[r, K.S_X] - a[AK.A_X], st[r, K.S_Y] - a[AK.A_Y])
            if d < best:
                best = d
                bx = st[r, K.S_X]
                by = st[r, K.S_Y]
        if a[AK.A_WAIT] <= 0.0 and n > 0:
            x0, y0, x1, y1, _, _ = _agent_way(a, rpts)
            ex = x1 - x0
            ey = y1 - y0
            travel = math.atan2(ey, ex)
            err = (travel + math.pi * a[AK.A_BACKWARDS] - a[AK.A_THETA] + math.pi) % (
                2.0 * math.pi) - math.pi
            if math.hypot(ex, ey) > 1e-9 and abs(err) <= _AGENT_ALIGNED:
                c = math.cos(travel)
                s = math.sin(travel)
                reach = a[AK.A_HALF_LENGTH] + AKM.STOP_GAP + radius
                side = a[AK.A_HALF_WIDTH] + radius + _AGENT_SIDE
                first = math.inf
                for r in range(n):
                    dx = st[r, K.S_X] - a[AK.A_X]
                    dy = st[r, K.S_Y] - a[AK.A_Y]
                    fx = c * dx + s * dy
                    fy = -s * dx + c * dy
                    if 0.0 < fx < reach and abs(fy) < side and fx < first:
                        first = fx
                        bx = st[r, K.S_X]
                        by = st[r, K.S_Y]
        AK.move_agents(agents[i:i + 1], rpts, rpause, bx, by, radius, dt)


@njit(cache=True, nogil=True)
def agent_bodies(agents, out):  # pragma: no cover - compiled
    """Every agent's body now as a rectangle ``(x, y, heading, half_length,
    half_width)`` [m, rad] (a person: the square around its disc), written to ``out``
    (at least ``len(agents)`` rows); returns their count."""
    for i in range(agents.shape[0]):
        a = agents[i]
        out[i, 0] = a[AK.A_X]
        out[i, 1] = a[AK.A_Y]
        out[i, 2] = a[AK.A_THETA]
        out[i, 3] = a[AK.A_HALF_LENGTH]
        out[i, 4] = a[AK.A_HALF_WIDTH]
    return agents.shape[0]


@njit(cache=True, nogil=True)
def agent_keepout(agents, rpts, ahead, out):  # pragma: no cover - compiled
    """Where each agent drives next: capsules ``(x0, y0, x1, y1, radius)`` [m] from the
    agent along its route for ``half_length + ahead`` metres (at most 3 segments), of
    the radius of its footprint's bounding circle; for an agent standing still (kept
    waiting, turning or pausing) both ways along its route, since a blocked agent turns
    back. Written to ``out`` (at least ``6 * len(agents)`` rows); returns their count."""
    k = 0
    for i in range(agents.shape[0]):
        a = agents[i]
        hl = a[AK.A_HALF_LENGTH]
        hw = a[AK.A_HALF_WIDTH]
        bound = hl if a[AK.A_SHAPE] == AK.SHAPE_DISC else math.hypot(hl, hw)
        ways = 1 if a[AK.A_V] > 0.0 else 2
        for w in range(ways):
            px = a[AK.A_X]
            py = a[AK.A_Y]
            left = hl + ahead
            way = int(a[AK.A_DIR])
            seg = int(a[AK.A_SEG])
            if w == 1:  # back along the same segment first
                seg = seg + way
                way = -way
            for _ in range(3):
                if way > 0 and seg >= int(a[AK.A_ROUTE_END]):
                    seg = int(a[AK.A_ROUTE_START])
                elif way < 0 and seg <= int(a[AK.A_ROUTE_START]):
                    seg = int(a[AK.A_ROUTE_END])
                nxt = seg + way
                qx = rpts[nxt, 0]
                qy = rpts[nxt, 1]
                d = math.hypot(qx - px, qy - py)
                if d > left:
                    qx = px + (qx - px) * (left / d)
                    qy = py + (qy - py) * (left / d)
                    d = left
                out[k, 0] = px
                out[k, 1] = py
                out[k, 2] = qx
                out[k, 3] = qy
                out[k, 4] = bound
                k += 1
                left -= d
                if left <= 1e-9:
                    break
                px = qx
                py = qy
                seg = nxt
    return k


@njit(cache=True, nogil=True)
def fleet_observe(st, pr, fp, occ, clearance, pts, arc, off, rays, obs, ranges, agents,
                  phase, hold):  # pragma: no cover - compiled
    """Fill every robot's observation row and lidar ranges from the states."""
    n = st.shape[0]
    k = int(pr[K.P_K])
    nr = rays.shape[0]
    radius = pr[K.P_RADIUS]
    max_range = pr[K.P_LIDAR_RANGE]
    kn = int(fp[FP_NEIGHBOURS])
    nrange = fp[FP_NEIGH_RANGE]
    vscale = 2.0 * pr[K.P_VMAX]
    base = 2 * k + nr + 5
    near_d = np.empty(n)
    discs = np.zeros((n, AK.N_AGENT))  # the robots in lidar range, as the agents' discs
    for j in range(n):
        discs[j, AK.A_SHAPE] = AK.SHAPE_DISC
        discs[j, AK.A_HALF_LENGTH] = radius
        discs[j, AK.A_HALF_WIDTH] = radius
    for i in range(n):
        p0 = off[i, 0]
        p1 = off[i, 1]
        K.observe(st[i], pr, occ, clearance, pts[p0:p1], arc[p0:p1], rays, obs[i], ranges[i],
                  agents)
        x = st[i, K.S_X]
        y = st[i, K.S_Y]
        c = math.cos(st[i, K.S_THETA])
        s = math.sin(st[i, K.S_THETA])
        # The lidar sees the other robots within its range: discs, as the agents' people.
        m = 0
        for j in range(n):
            near_d[j] = math.inf
            if j == i:
                continue
            d = math.hypot(st[j, K.S_X] - x, st[j, K.S_Y] - y)
            near_d[j] = d
            if d - radius < max_range:
                discs[m, AK.A_X] = st[j, K.S_X]
                discs[m, AK.A_Y] = st[j, K.S_Y]
                m += 1
        if m:
            seen = discs[:m]
            for q in range(nr):
                dx = c * rays[q, 0] - s * rays[q, 1]
                dy = s * rays[q, 0] + c * rays[q, 1]
                t = AK.ray_to_agents(x, y, dx, dy, seen, ranges[i, q])
                if t < ranges[i, q]:
                    ranges[i, q] = t
                    obs[i, 2 * k + q] = t / max_range
        # The k nearest robots: present, position and velocity relative to this one.
        vx = st[i, FS_VX]
        vy = st[i, FS_VY]
        for q in range(kn):
            best = -1
            bd = math.inf
            for j in range(n):
                if near_d[j] < bd:
                    bd = near_d[j]
                    best = j
            o = base + q * NEIGHBOUR_WIDTH
            if best < 0:
                for u in range(NEIGHBOUR_WIDTH):
                    obs[i, o + u] = 0.0
                continue
            near_d[best] = math.inf
            obs[i, o] = 1.0
            _put_vector(obs[i], o + 1, st[best, K.S_X] - x, st[best, K.S_Y] - y, c, s, nrange)
            _put_vector(obs[i], o + 3, st[best, FS_VX] - vx, st[best, FS_VY] - vy, c, s,
                          vscale)
        o = base + kn * NEIGHBOUR_WIDTH
        nph = int(fp[FP_PHASES])
        for u in range(nph):
            obs[i, o + u] = 1.0 if phase[i] == u else 0.0
        obs[i, o + nph] = 1.0 if hold[i] else 0.0


@njit(cache=True, nogil=True)
def fleet_step(st, act, pr, fp, occ, clearance, pts, arc, off, terms, agents, rpts, rpause,
               contact, old):  # pragma: no cover - compiled
    """One control period for every robot (motion, contacts, projection, reward terms; the
    observation is :func:`fleet_observe`'s); returns the number of new robot-robot contacts
    (pairs) of the step, or -1 - i for a non-finite action of robot i (nothing changed).

    ``act`` (N, 3): speed and turn actions in [-1, 1] (clipped) and a reverse speed [m/s]
    (the navigation stack backing up, else 0); ``contact`` (N,) gets each robot's contact
    code; ``old`` (N, 3) is scratch. Terms per robot as the single robot's ``T_*``
    (``T_GOAL`` stays 0: the env rewards tasks, not arrivals at path ends)."""
    n = st.shape[0]
    for i in range(n):
        if not (math.isfinite(act[i, 0]) and math.isfinite(act[i, 1])):
            return -1 - i
    dt = pr[K.P_DT]
    radius = pr[K.P_RADIUS]
    res = pr[K.P_RES]
    ox = pr[K.P_OX]
    oy = pr[K.P_OY]
    if agents.shape[0]:
        _move_agents(agents, rpts, rpause, st, radius, dt)
    # Every robot moves; a move into a shelf or an agent is not made.
    for i in range(n):
        contact[i] = NO_CONTACT
        st[i, FS_ROBOT_HIT] = 0.0
        st[i, FS_SHELF_HIT] = 0.0
        st[i, K.S_AGENT_HIT] = 0.0
        old[i, 0] = st[i, K.S_X]
        old[i, 1] = st[i, K.S_Y]
        old[i, 2] = st[i, K.S_THETA]
        if st[i, FS_PAUSE] > 0.0:
            st[i, FS_PAUSE] = max(st[i, FS_PAUSE] - dt, 0.0)
            st[i, K.S_V] = 0.0
            st[i, K.S_W] = 0.0
            continue
        a0 = min(max(act[i, 0], -1.0), 1.0)
        a1 = min(max(act[i, 1], -1.0), 1.0)
        x, y, th, v, w = _integrate(st[i], a0, a1, act[i, 2], pr)
        if K.collides(x, y, radius, occ, clearance, res, ox, oy):
            contact[i] = SHELF
            st[i, FS_SHELF_HIT] = 1.0
        else:
            hit = AK.hits_agent(x, y, radius, agents) if agents.shape[0] else -1
            if hit >= 0:
                contact[i] = AGENT
                st[i, K.S_AGENT_HIT] = hit + 1
        if contact[i] != NO_CONTACT:
            st[i, K.S_V] = 0.0
            st[i, K.S_W] = 0.0
            st[i, FS_PAUSE] = fp[FP_PAUSE]
            continue
        st[i, K.S_X] = x
        st[i, K.S_Y] = y
        st[i, K.S_THETA] = th
        st[i, K.S_V] = v
        st[i, K.S_W] = w
    # Robot-robot: both moves of an overlapping pair are undone, until none is left.
    lim = 4.0 * radius * radius
    pairs = 0
    changed = True
    while changed:
        changed = False
        for i in range(n):
            for j in range(i + 1, n):
                dx = st[i, K.S_X] - st[j, K.S_X]
                dy = st[i, K.S_Y] - st[j, K.S_Y]
                if dx * dx + dy * dy >= lim:
                    continue
                if st[i, FS_ROBOT_HIT] == 0.0 and st[j, FS_ROBOT_HIT] == 0.0:
                    pairs += 1
                for r, other in ((i, j), (j, i)):
                    if st[r, FS_ROBOT_HIT] == 0.0:
                        st[r, FS_ROBOT_HIT] = other + 1
                    contact[r] = ROBOT
                    if st[r, K.S_X] != old[r, 0] or st[r, K.S_Y] != old[r, 1]:
                        st[r, K.S_X] = old[r, 0]
                        st[r, K.S_Y] = old[r, 1]
                        st[r, K.S_THETA] = old[r, 2]
                        changed = True
                    st[r, K.S_V] = 0.0
                    st[r, K.S_W] = 0.0
                    st[r, FS_PAUSE] = fp[FP_PAUSE]
    # Projection on the own path, reward terms.
    for i in range(n):
        x = st[i, K.S_X]
        y = st[i, K.S_Y]
        st[i, FS_VX] = (x - old[i, 0]) / dt
        st[i, FS_VY] = (y - old[i, 1]) / dt
        p0 = off[i, 0]
        p1 = off[i, 1]
        ppts = pts[p0:p1]
        parc = arc[p0:p1]
        old_arc = st[i, K.S_ARC]
        seg, s_arc, cross = K.project(x, y, ppts, parc, int(st[i, K.S_SEG]),
                                      pr[K.P_WINDOW_BACK], pr[K.P_WINDOW_AHEAD])
        st[i, K.S_SEG] = seg
        st[i, K.S_ARC] = s_arc
        st[i, K.S_CROSS] = cross
        m = p1 - p0
        goal_dist = math.hypot(ppts[m - 1, 0] - x, ppts[m - 1, 1] - y)
        st[i, K.S_GOAL_DIST] = goal_dist
        gain = s_arc - old_arc
        t = terms[i]
        t[K.T_PROGRESS] = pr[K.P_W_PROGRESS] * gain
        t[K.T_CROSS] = -pr[K.P_W_CROSS] * min(abs(cross), pr[K.P_CROSS_SCALE])
        t[K.T_TIME] = -pr[K.P_W_TIME]
        t[K.T_GOAL] = 0.0
        t[K.T_COLLISION] = -pr[K.P_COLLISION_PENALTY] if contact[i] != NO_CONTACT else 0.0
        t[K.T_TOTAL] = t[K.T_PROGRESS] + t[K.T_CROSS] + t[K.T_TIME] + t[K.T_COLLISION]
        t[K.T_ARC_GAIN] = gain
        t[K.T_CROSS_ERROR] = cross
        t[K.T_GOAL_DIST] = goal_dist
    return pairs


@njit(cache=True, nogil=True)
def write_path(st, pr, pts, arc, off, i, points):  # pragma: no cover - compiled
    """Put ``points`` (M >= 1, 2) in robot ``i``'s slot (it fits), with their arc length,
    and project the robot on them from scratch (one point is a path that stays there)."""
    p0 = off[i, 0]
    m = points.shape[0]
    for k in range(m):
        pts[p0 + k, 0] = points[k, 0]
        pts[p0 + k, 1] = points[k, 1]
    if m == 1:
        pts[p0 + 1, 0] = points[0, 0]
        pts[p0 + 1, 1] = points[0, 1]
        m = 2
    arc[p0] = 0.0
    for k in range(1, m):
        arc[p0 + k] = arc[p0 + k - 1] + math.hypot(pts[p0 + k, 0] - pts[p0 + k - 1, 0],
                                                   pts[p0 + k, 1] - pts[p0 + k - 1, 1])
    off[i, 1] = p0 + m
    seg, s_arc, cross = K.project(st[i, K.S_X], st[i, K.S_Y], pts[p0:p0 + m], arc[p0:p0 + m],
                                  0, 0.0, math.inf)
    st[i, K.S_SEG] = seg
    st[i, K.S_ARC] = s_arc
    st[i, K.S_CROSS] = cross
    st[i, K.S_GOAL_DIST] = math.hypot(pts[p0 + m - 1, 0] - st[i, K.S_X],
                                      pts[p0 + m - 1, 1] - st[i, K.S_Y])


# Controller parameter slots (the scripted fleet controller).
CP_MIN_LA = 0
CP_MAX_LA = 1
CP_LA_TIME = 2
CP_ROTATE = 3
CP_ROT_GAIN = 4
CP_MIN_TURN_R = 5
CP_GOAL_GAIN = 6
CP_MIN_SPEED = 7
CP_STOP = 8  # [m] stop for what is this close in the way
CP_SEE_ROBOTS = 9  # 1: stop for robots too (reactive), 0: for agents only
CP_ARRIVE = 10  # [m] from the path's end at which the robot stops
CP_CORNER = 11  # [rad] >0: stop at vertices that turn more than this, then turn on the spot
CP_PREDICT = 12  # [s] of a moving agent's way ahead the robot keeps out of its braking path
N_CPARAMS = 13
#: [m] a robot's way keeps from agents standing still
_STILL_MARGIN = 0.03
#: [m] of path over which the robot's offset from it is taken to vanish (pure pursuit
#: with a 0.2-0.35 m look-ahead converges within about two look-aheads)
_CONVERGE = 0.6


@njit(cache=True, nogil=True, inline="always")
def _pt_seg2(px, py, ax, ay, bx, by):  # pragma: no cover - compiled
    dx = bx - ax
    dy = by - ay
    ll = dx * dx + dy * dy
    t = 0.0
    if ll > 0.0:
        t = min(1.0, max(0.0, ((px - ax) * dx + (py - ay) * dy) / ll))
    ex = ax + t * dx - px
    ey = ay + t * dy - py
    return ex * ex + ey * ey


@njit(cache=True, nogil=True)
def _seg_seg_dist(ax, ay, bx, by, cx, cy, dx, dy):  # pragma: no cover - compiled
    """Distance between segments ab and cd."""
    d1 = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
    d2 = (bx - ax) * (dy - ay) - (by - ay) * (dx - ax)
    d3 = (dx - cx) * (ay - cy) - (dy - cy) * (ax - cx)
    d4 = (dx - cx) * (by - cy) - (dy - cy) * (bx - cx)
    if d1 * d2 < 0.0 and d3 * d4 < 0.0:
        return 0.0
    return math.sqrt(min(_pt_seg2(ax, ay, cx, cy, dx, dy), _pt_seg2(bx, by, cx, cy, dx, dy),
                         _pt_seg2(cx, cy, ax, ay, bx, by), _pt_seg2(dx, dy, ax, ay, bx, by)))


@njit(cache=True, nogil=True)
def _crossing_agent(x, y, c, s, v, radius, acc, stop, horizon, agents):  # pragma: no cover
    """True when a moving agent's way over the next ``horizon`` seconds (its footprint's
    bounding circle swept along its motion) meets the robot's braking path: the robot's
    disc swept ``v^2 / 2 acc + stop`` metres straight ahead. The lidar stop sees what is
    in the robot's way now; this sees an agent about to cross it."""
    reach = v * v / (2.0 * acc) + stop
    ex = x + c * reach
    ey = y + s * reach
    for a in range(agents.shape[0]):
        va = agents[a, AK.A_V]
        if va <= 0.0:
            continue
        hl = agents[a, AK.A_HALF_LENGTH]
        hw = agents[a, AK.A_HALF_WIDTH]
        bound = hl if agents[a, AK.A_SHAPE] == AK.SHAPE_DISC else math.hypot(hl, hw)
        ax = agents[a, AK.A_X]
        ay = agents[a, AK.A_Y]
        if math.hypot(ax - x, ay - y) > reach + bound + radius + va * horizon:
            continue
        th = agents[a, AK.A_THETA] + math.pi * agents[a, AK.A_BACKWARDS]
        bx = ax + math.cos(th) * va * horizon
        by = ay + math.sin(th) * va * horizon
        if _seg_seg_dist(x, y, ex, ey, ax, ay, bx, by) < bound + radius:
            return True
    return False


@njit(cache=True, nogil=True)
def _agent_gap(x, y, a, exact):  # pragma: no cover - compiled
    """Distance [m] from the point (x, y) to agent row ``a``'s footprint (0 inside): its
    outline when ``exact``, else its bounding circle (a rectangle may turn within it)."""
    dx = x - a[AK.A_X]
    dy = y - a[AK.A_Y]
    if a[AK.A_SHAPE] == AK.SHAPE_DISC:
        return max(math.hypot(dx, dy) - a[AK.A_HALF_LENGTH], 0.0)
    if not exact:
        return max(math.hypot(dx, dy) - math.hypot(a[AK.A_HALF_LENGTH],
                                                   a[AK.A_HALF_WIDTH]), 0.0)
    c = math.cos(a[AK.A_THETA])
    s = math.sin(a[AK.A_THETA])
    lx = c * dx + s * dy
    ly = -s * dx + c * dy
    qx = max(abs(lx) - a[AK.A_HALF_LENGTH], 0.0)
    qy = max(abs(ly) - a[AK.A_HALF_WIDTH], 0.0)
    return math.hypot(qx, qy)


@njit(cache=True, nogil=True)
def _still_block(pts, arc, p0, p1, seg, s_arc, reach, x, y, radius, margin,
                 agents):  # pragma: no cover - compiled
    """Arc length [m] ahead of ``s_arc`` along the robot's own path at which its disc
    would come within ``margin`` of an agent standing still (inf: none within
    ``reach``), checked every 5 cm, both on the path and where the robot drives: its
    offset from the path now, shrinking to none over ``_CONVERGE`` metres. A forklift is
    its exact rectangle while the robot is within reach of its corners (it does not
    turn then), else its bounding circle. An agent the robot is already nearer than
    ``margin`` to blocks only where the way comes nearer still (the robot may drive
    away from it)."""
    m = p1 - p0
    length = arc[p1 - 1]
    end = min(length, s_arc + reach)
    best = math.inf
    j = seg
    seg_len = arc[p0 + j + 1] - arc[p0 + j]
    u = 0.0 if seg_len <= 0.0 else min(max((s_arc - arc[p0 + j]) / seg_len, 0.0), 1.0)
    ox = x - (pts[p0 + j, 0] + u * (pts[p0 + j + 1, 0] - pts[p0 + j, 0]))
    oy = y - (pts[p0 + j, 1] + u * (pts[p0 + j + 1, 1] - pts[p0 + j, 1]))
    for k in range(agents.shape[0]):
        a = agents[k]
        if a[AK.A_V] > 0.0:
            continue
        bound = math.hypot(a[AK.A_HALF_LENGTH], a[AK.A_HALF_WIDTH])
        if a[AK.A_SHAPE] == AK.SHAPE_DISC:
            bound = a[AK.A_HALF_LENGTH]
        d0 = math.hypot(x - a[AK.A_X], y - a[AK.A_Y])
        if d0 > reach + bound + radius + margin:
            continue
        exact = d0 <= bound + radius + _AGENT_TURN_MARGIN
        lim = min(margin, _agent_gap(x, y, a, exact) - radius - 0.005)
        j = seg
        q = 1
        while True:
            s = s_arc + 0.05 * q
            if s > end or s - s_arc >= best:
                break
            q += 1
            while j < m - 2 and arc[p0 + j + 1] < s:
                j += 1
            seg_len = arc[p0 + j + 1] - arc[p0 + j]
            u = 0.0 if seg_len <= 0.0 else min((s - arc[p0 + j]) / seg_len, 1.0)
            px = pts[p0 + j, 0] + u * (pts[p0 + j + 1, 0] - pts[p0 + j, 0])
            py = pts[p0 + j, 1] + u * (pts[p0 + j + 1, 1] - pts[p0 + j, 1])
            f = max(0.0, 1.0 - (s - s_arc) / _CONVERGE)
            if _agent_gap(px, py, a, exact) - radius < lim or \
                    _agent_gap(px + f * ox, py + f * oy, a, exact) - radius < lim:
                best = s - s_arc
                break
    return best


@njit(cache=True, nogil=True)
def _gap_ahead(x, y, c, s, radius, rng, rays, angle, max_range):  # pragma: no cover
    """Distance from the robot's front to the nearest lidar hit (ranges ``rng``) in the
    corridor of its width (+5 cm a side) towards ``angle`` [rad] off the heading."""
    ca = math.cos(angle)
    sa = math.sin(angle)
    best = math.inf
    for q in range(rays.shape[0]):
        r = rng[q]
        if r >= max_range:
            continue
        px = r * (ca * rays[q, 0] + sa * rays[q, 1])
        py = r * (-sa * rays[q, 0] + ca * rays[q, 1])
        if px > 0.0 and abs(py) < radius + 0.05 and px - radius < best:
            best = px - radius
    return best


@njit(cache=True, nogil=True)
def _next_corner(pts, arc, p0, p1, seg, s_arc, angle, skip):  # pragma: no cover
    """Arc length [m] of the first vertex after segment ``seg`` where the path turns by
    more than ``angle`` [rad] and that lies more than ``skip`` ahead; the path's length if
    none."""
    m = p1 - p0
    cos_lim = math.cos(angle)
    px = 0.0
    py = 0.0
    have = False
    for j in range(seg, m - 1):
        ex = pts[p0 + j + 1, 0] - pts[p0 + j, 0]
        ey = pts[p0 + j + 1, 1] - pts[p0 + j, 1]
        n = math.hypot(ex, ey)
        if n < 1e-9:
            continue
        ex /= n
        ey /= n
        if have and px * ex + py * ey < cos_lim and arc[p0 + j] - s_arc > skip:
            return arc[p0 + j]
        px = ex
        py = ey
        have = True
    return arc[p1 - 1]


@njit(cache=True, nogil=True)
def pursue(st, pr, cp, pts, arc, off, hold, ranges, agent_ranges, rays, agent_rays,
           agents, out):  # pragma: no cover
    """Regulated pure pursuit of every robot on its own path (see ``controller``);
    ``ranges`` along ``rays`` see everything, ``agent_ranges`` along ``agent_rays`` only
    the moving agents (``agents``, whose motion the robot also looks ahead on)."""
    n = st.shape[0]
    vmax = pr[K.P_VMAX]
    wmax = pr[K.P_WMAX]
    radius = pr[K.P_RADIUS]
    max_range = pr[K.P_LIDAR_RANGE]
    for i in range(n):
        p0 = off[i, 0]
        p1 = off[i, 1]
        m = p1 - p0
        gx = pts[p1 - 1, 0]
        gy = pts[p1 - 1, 1]
        x = st[i, K.S_X]
        y = st[i, K.S_Y]
        th = st[i, K.S_THETA]
        goal_dist = math.hypot(gx - x, gy - y)
        # A held robot's released path ends in its cell: it brakes to a stop there.
        if goal_dist <= cp[CP_ARRIVE]:
            out[i, 0] = -1.0
            out[i, 1] = 0.0
            continue
        v_now = st[i, K.S_V]
        la = min(max(cp[CP_LA_TIME] * v_now, cp[CP_MIN_LA]), cp[CP_MAX_LA])
        s_arc = st[i, K.S_ARC]
        target = s_arc + la
        length = arc[p1 - 1]
        stop_at = length  # [m] of arc where the robot must be at rest (a corner, the end)
        if cp[CP_CORNER] > 0.0:
            stop_at = _next_corner(pts, arc, p0, p1, int(st[i, K.S_SEG]), s_arc,
                                   cp[CP_CORNER], 2.0 * cp[CP_ARRIVE])
            target = min(target, stop_at)
        if target >= length:
            qx = gx
            qy = gy
        else:
            j = int(st[i, K.S_SEG])
            while j < m - 2 and arc[p0 + j + 1] < target:
                j += 1
            seg_len = arc[p0 + j + 1] - arc[p0 + j]
            u = 0.0 if seg_len <= 0.0 else (target - arc[p0 + j]) / seg_len
            qx = pts[p0 + j, 0] + u * (pts[p0 + j + 1, 0] - pts[p0 + j, 0])
            qy = pts[p0 + j, 1] + u * (pts[p0 + j + 1, 1] - pts[p0 + j, 1])
        c = math.cos(th)
        s = math.sin(th)
        lx = c * (qx - x) + s * (qy - y)
        ly = -s * (qx - x) + c * (qy - y)
        d = max(math.hypot(lx, ly), 1e-6)
        alpha = math.atan2(ly, lx)
        ahead = math.inf
        if cp[CP_STOP] > 0.0:
            if cp[CP_SEE_ROBOTS] > 0.0:
                rng = ranges[i]
                rr = rays
            else:
                rng = agent_ranges[i]
                rr = agent_rays
            ahead = min(_gap_ahead(x, y, c, s, radius, rng, rr, 0.0, max_range),
                        _gap_ahead(x, y, c, s, radius, rng, rr, alpha, max_range))
            if cp[CP_SEE_ROBOTS] <= 0.0 and agents.shape[0] and m > 1:
                # agents standing still are not on that scan: the robot stops where its
                # way along its path (not its heading) comes near one (N = 10, 10
                # people, seed 1013: a robot stood 9 minutes beside a stopped forklift
                # whose side was in the corridor of its heading; its path passed it
                # 0.1 m clear. Seed 1001: the margin grown by the cross-track error, 0.1
                # m, stopped a robot whose path passed a forklift's corner 0.1 m clear)
                reach = v_now * v_now / (2.0 * pr[K.P_ACC]) + cp[CP_STOP] + \
                    vmax * pr[K.P_DT] + 0.1
                ahead = min(ahead, _still_block(
                    pts, arc, p0, p1, int(st[i, K.S_SEG]), s_arc, reach, x, y, radius,
                    _STILL_MARGIN, agents))
            if cp[CP_PREDICT] > 0.0 and agents.shape[0] and _crossing_agent(
                    x, y, c, s, max(v_now, 0.0), radius, pr[K.P_ACC], cp[CP_STOP],
                    cp[CP_PREDICT], agents):
                ahead = 0.0
        if abs(alpha) > cp[CP_ROTATE] or ahead < cp[CP_STOP]:
            # stopped, it still turns towards its way (turning a disc on the spot
            # touches nothing): a heading askew towards a forklift beside the way
            # kept it seeing the forklift "ahead" for good
            v = 0.0
            w = max(-wmax, min(wmax, cp[CP_ROT_GAIN] * alpha))
        else:
            curv = 2.0 * math.sin(alpha) / d
            v = vmax
            if abs(curv) * cp[CP_MIN_TURN_R] > 1.0:
                v /= abs(curv) * cp[CP_MIN_TURN_R]
            v = min(v, cp[CP_GOAL_GAIN] * goal_dist)
            if cp[CP_CORNER] > 0.0:  # brake to be (almost) at rest at the next corner
                v = min(v, math.sqrt(2.0 * pr[K.P_ACC] * max(stop_at - s_arc, 0.0)))
            v = max(v, cp[CP_MIN_SPEED])
            if ahead < math.inf:
                room = ahead - cp[CP_STOP] - v_now * pr[K.P_DT]
                v = min(v, math.sqrt(2.0 * pr[K.P_ACC] * max(room, 0.0)))
            w = v * curv
            if abs(w) > wmax:
                w = math.copysign(wmax, w)
                v = wmax / abs(curv)
        out[i, 0] = min(max(2.0 * v / vmax - 1.0, -1.0), 1.0)
        out[i, 1] = min(max(w / wmax, -1.0), 1.0)


@njit(cache=True, nogil=True)
def agent_scan(st, pr, rays, agents, out):  # pragma: no cover - compiled
    """Lidar ranges that see only the moving agents, those driving now (for stopping
    for people; ``pursue`` checks its path against those standing still)."""
    max_range = pr[K.P_LIDAR_RANGE]
    near = np.empty(agents.shape[0])
    for i in range(st.shape[0]):
        c = math.cos(st[i, K.S_THETA])
        s = math.sin(st[i, K.S_THETA])
        for k in range(agents.shape[0]):  # no ray meets an agent nearer than this
            near[k] = math.hypot(agents[k, AK.A_X] - st[i, K.S_X],
                                 agents[k, AK.A_Y] - st[i, K.S_Y]) - math.hypot(
                agents[k, AK.A_HALF_LENGTH], agents[k, AK.A_HALF_WIDTH])
        for q in range(rays.shape[0]):
            dx = c * rays[q, 0] - s * rays[q, 1]
            dy = s * rays[q, 0] + c * rays[q, 1]
            best = max_range
            for k in range(agents.shape[0]):
                if agents[k, AK.A_V] > 0.0 and near[k] < best:
                    t = AK.ray_to_agent(st[i, K.S_X], st[i, K.S_Y], dx, dy, agents[k])
                    if t < best:
                        best = t
            out[i, q] = best


@njit(cache=True, nogil=True)
def _drift(st, pr, ppts, parc, a0, a1, to_end):  # pragma: no cover - compiled
    """The largest |cross-track| [m] of one robot (state row ``st``) on its path
    (``ppts``, ``parc``) over one control period under the action (a0, a1), then braking
    to rest at its deceleration with the turn command a1 held. With ``to_end`` the
    distance to the path's last point instead."""
    q = st.copy()  # the robot as it would move
    seg = int(st[K.S_SEG])
    worst = 0.0
    first = True
    while first or q[K.S_V] > 0.0:
        x, y, th, v, w = _integrate(q, a0, a1, 0.0, pr)
        q[K.S_X] = x
        q[K.S_Y] = y
        q[K.S_THETA] = th
        q[K.S_V] = v
        q[K.S_W] = w
        if to_end:
            cross = math.hypot(x - ppts[-1, 0], y - ppts[-1, 1])
        else:
            seg, _s, cross = K.project(x, y, ppts, parc, seg, pr[K.P_WINDOW_BACK],
                                       pr[K.P_WINDOW_AHEAD])
        worst = max(worst, abs(cross))
        first = False
        a0 = -1.0  # then braking to rest
    return worst


@njit(cache=True, nogil=True)
def track_shield(st, pr, pts, arc, off, to_end, act, alt, limit, out):  # pragma: no cover
    """Keep every robot within ``limit`` [m] of its own path. A robot whose action (``act``
    row, in [-1, 1]) would take it farther, over the period and the stop after it, gets the
    faster of two slower speed commands with the same turn where one does not; else the
    fallback action ``alt`` (the scripted controller's, which turns back towards the
    path) where that does not; else a stop with whichever of those turns drifts least.
    A robot already farther off (a new path, a contact) may take any action that gets it
    no farther. Where ``to_end[i]`` the distance kept is to the path's last point (a
    robot released only its own cell, whose path runs from where it stood to the centre).
    ``out[i]`` is 0 where the action was kept, 1 slowed, 2 the fallback's, 3 stopped.
    ``act`` is changed in place."""
    n = st.shape[0]
    for i in range(n):
        out[i] = 0
        p0 = off[i, 0]
        p1 = off[i, 1]
        if p1 - p0 < 2:
            continue
        ppts = pts[p0:p1]
        parc = arc[p0:p1]
        a0 = act[i, 0]
        a1 = act[i, 1]
        e = to_end[i]
        now = (math.hypot(st[i, K.S_X] - ppts[-1, 0], st[i, K.S_Y] - ppts[-1, 1]) if e
               else abs(st[i, K.S_CROSS]))
        bound = max(limit, now)
        if _drift(st[i], pr, ppts, parc, a0, a1, e) <= bound:
            continue
        out[i] = 1
        for f in (0.5, 0.25):
            b0 = -1.0 + f * (a0 + 1.0)
            if _drift(st[i], pr, ppts, parc, b0, a1, e) <= bound:
                act[i, 0] = b0
                break
        else:
            out[i] = 2
            if _drift(st[i], pr, ppts, parc, alt[i, 0], alt[i, 1], e) <= bound:
                act[i, 0] = alt[i, 0]
                act[i, 1] = alt[i, 1]
                continue
            out[i] = 3
            best = a1
            bd = _drift(st[i], pr, ppts, parc, -1.0, a1, e)
            for c in (alt[i, 1], 0.0):
                d = _drift(st[i], pr, ppts, parc, -1.0, c, e)
                if d < bd:
                    bd = d
                    best = c
            act[i, 0] = -1.0
            act[i, 1] = best
