"""Compiled kernels of the world model (private; numba only).

One environment step is one call of :func:`step`: it integrates the unicycle, tests the
disc for collision, projects the robot on the reference path, casts the lidar, builds the
observation and the reward terms, all into preallocated arrays. Splitting that into
several compiled calls with numpy between them was measured about 4x slower.

The index constants below name the slots of the packed arrays; :class:`mlb_nav_env.world.World`
fills them.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .agents import agent_bounds, agents_within, hits_agent, move_agents, ray_to_agents_among

# Slots of the parameter vector (float64).
P_DT = 0
P_VMAX = 1
P_WMAX = 2
P_ACC = 3
P_ANG_ACC = 4
P_RADIUS = 5
P_LIDAR_RANGE = 6
P_GOAL_TOL = 7
P_W_PROGRESS = 8
P_W_CROSS = 9
P_W_TIME = 10
P_GOAL_REWARD = 11
P_COLLISION_PENALTY = 12
P_RES = 13
P_OX = 14
P_OY = 15
P_SPACING = 16
P_WP_SCALE = 17
P_GOAL_SCALE = 18
P_CROSS_SCALE = 19
P_K = 20
P_WINDOW_BACK = 21
P_WINDOW_AHEAD = 22
N_PARAMS = 23

# Slots of the state vector (float64).
S_X = 0
S_Y = 1
S_THETA = 2
S_V = 3
S_W = 4
S_ARC = 5
S_SEG = 6
S_CROSS = 7
S_GOAL_DIST = 8
S_AGENT_HIT = 9  # 1 + index of the agent the robot collided with, 0 for none
N_STATE = 10

# Slots of the reward-terms vector (float64).
T_PROGRESS = 0
T_CROSS = 1
T_TIME = 2
T_GOAL = 3
T_COLLISION = 4
T_TOTAL = 5
T_ARC_GAIN = 6
T_CROSS_ERROR = 7
T_GOAL_DIST = 8
N_TERMS = 9

# Step status codes.
RUNNING = 0
ARRIVED = 1
COLLIDED = 2
BAD_ACTION = -1

_SKIP_MARGIN = 1.5  # [cells] a point in a cell is >= clearance - sqrt(2) cells from any obstacle
_TIE = 1e-12  # [m] a ray crossing both cell borders this close together passes a corner


@njit(cache=True, nogil=True)
def blocked(occ, r, c):  # pragma: no cover - compiled
    """True for an occupied cell or any cell outside the grid."""
    if r < 0 or c < 0 or r >= occ.shape[0] or c >= occ.shape[1]:
        return True
    return occ[r, c] != 0


@njit(cache=True, nogil=True)
def collides(x, y, radius, occ, clearance, res, ox, oy):  # pragma: no cover - compiled
    """True when the disc (x, y, radius) [m] overlaps an occupied cell (or leaves the grid).

    ``clearance`` [m] is the distance from each cell centre to the nearest blocked cell
    centre; a point of a cell is at least ``clearance - sqrt(2) * res`` from every blocked
    cell's square, which rejects most tests in O(1). The rest test the squares of the
    cells under the disc's bounding box exactly.
    """
    gx = (x - ox) / res
    gy = (y - oy) / res
    c = math.floor(gx)
    r = math.floor(gy)
    if r < 0 or c < 0 or r >= occ.shape[0] or c >= occ.shape[1]:
        return True
    if clearance[r, c] - _SKIP_MARGIN * res > radius:
        return False
    r0 = math.floor((y - radius - oy) / res)
    r1 = math.floor((y + radius - oy) / res)
    c0 = math.floor((x - radius - ox) / res)
    c1 = math.floor((x + radius - ox) / res)
    rr = radius * radius
    for i in range(r0, r1 + 1):
        y0 = oy + i * res
        dy = 0.0
        if y < y0:
            dy = y0 - y
        elif y > y0 + res:
            dy = y - y0 - res
        for j in range(c0, c1 + 1):
            if not blocked(occ, i, j):
                continue
            x0 = ox + j * res
            dx = 0.0
            if x < x0:
                dx = x0 - x
            elif x > x0 + res:
                dx = x - x0 - res
            if dx * dx + dy * dy < rr:
                return True
    return False


@njit(cache=True, nogil=True)
def cast_ray(x, y, dx, dy, max_range, occ, clearance, res, ox, oy):  # pragma: no cover
    """Distance [m] from (x, y) along the unit direction (dx, dy) to the first occupied
    cell (or the grid's edge), at most ``max_range``.

    Exact on the grid, cells being closed squares (a ray through a cell corner hits the
    occupied cells beside it): far from obstacles it leaps by the cell's clearance (a
    safe distance); near them it walks the cells the ray crosses (Amanatides and Woo's
    traversal, integer steps, so rays along grid lines cannot stall).
    """
    h = occ.shape[0]
    w = occ.shape[1]
    leap = _SKIP_MARGIN * res
    step_c = 1 if dx > 0.0 else -1
    step_r = 1 if dy > 0.0 else -1
    delta_x = res / abs(dx) if dx != 0.0 else math.inf
    delta_y = res / abs(dy) if dy != 0.0 else math.inf
    t = 0.0
    while t < max_range:
        gx = (x + t * dx - ox) / res
        gy = (y + t * dy - oy) / res
        c = math.floor(gx)
        r = math.floor(gy)
        if r < 0 or c < 0 or r >= h or c >= w or occ[r, c] != 0:
            return t
        skip = clearance[r, c] - leap
        if skip > res:
            t += skip
            continue
        # Walk cell by cell until a hit, the range, or open space again.
        if dx > 0.0:
            next_x = t + (c + 1 - gx) * res / dx
        elif dx < 0.0:
            next_x = t + (c - gx) * res / dx
        else:
            next_x = math.inf
        if dy > 0.0:
            next_y = t + (r + 1 - gy) * res / dy
        elif dy < 0.0:
            next_y = t + (r - gy) * res / dy
        else:
            next_y = math.inf
        while True:
            if next_x + _TIE < next_y:
                t = next_x
                next_x += delta_x
                c += step_c
            elif next_y + _TIE < next_x:
                t = next_y
                next_y += delta_y
                r += step_r
            else:  # through a cell corner: the two cells beside it count (closed squares)
                t = min(next_x, next_y)
                if t >= max_range:
                    return max_range
                if blocked(occ, r, c + step_c) or blocked(occ, r + step_r, c):
                    return t
                next_x += delta_x
                next_y += delta_y
                c += step_c
                r += step_r
            if t >= max_range:
                return max_range
            if r < 0 or c < 0 or r >= h or c >= w or occ[r, c] != 0:
                return t
            skip = clearance[r, c] - leap
            if skip > 2.0 * res:
                break
        # Any point of the closed cell (r, c), the ray's point at t included, is at least
        # ``skip`` from every obstacle: leap from the cell just entered.
        t += skip
    return max_range


@njit(cache=True, nogil=True)
def project(px, py, pts, arc, seg, back, ahead):  # pragma: no cover - compiled
    """Nearest point of the polyline ``pts`` to (px, py), searched over the segments within
    ``back`` / ``ahead`` metres of arc length around segment ``seg``.

    Returns (segment, arc length [m] of the projection, signed cross-track error [m],
    positive when the point lies left of the path's direction).
    """
    m = pts.shape[0]
    lo = seg
    while lo > 0 and arc[seg] - arc[lo] < back:
        lo -= 1
    hi = seg
    while hi < m - 2 and arc[hi] - arc[seg] < ahead:
        hi += 1
    best = math.inf
    best_j = seg
    best_t = 0.0
    best_len = 0.0
    best_cross = 0.0
    for j in range(lo, hi + 1):
        ax = pts[j, 0]
        ay = pts[j, 1]
        ex = pts[j + 1, 0] - ax
        ey = pts[j + 1, 1] - ay
        l2 = ex * ex + ey * ey
        t = 0.0
        if l2 > 0.0:
            t = ((px - ax) * ex + (py - ay) * ey) / l2
            t = min(max(t, 0.0), 1.0)
        qx = ax + t * ex - px
        qy = ay + t * ey - py
        d2 = qx * qx + qy * qy
        if d2 < best:
            best = d2
            best_j = j
            best_t = t
            best_len = math.sqrt(l2)
            best_cross = ex * (py - ay) - ey * (px - ax)
    sign = 1.0 if best_cross >= 0.0 else -1.0
    return best_j, arc[best_j] + best_t * best_len, sign * math.sqrt(best)


@njit(cache=True, nogil=True)
def _put_vector(obs, i, dx, dy, cos_t, sin_t, scale):  # pragma: no cover - compiled
    """obs[i:i+2] = world vector (dx, dy) in the robot frame / scale, norm-clipped to 1."""
    xr = (cos_t * dx + sin_t * dy) / scale
    yr = (-sin_t * dx + cos_t * dy) / scale
    n = math.sqrt(xr * xr + yr * yr)
    if n > 1.0:
        xr /= n
        yr /= n
    obs[i] = min(max(xr, -1.0), 1.0)
    obs[i + 1] = min(max(yr, -1.0), 1.0)


@njit(cache=True, nogil=True)
def observe(st, pr, occ, clearance, pts, arc, rays, obs, ranges, agents):  # pragma: no cover
    """Fill ``obs`` (and the lidar ``ranges`` [m]) from the state; see the env docstring.
    The lidar sees the occupancy grid and the ``agents``."""
    x = st[S_X]
    y = st[S_Y]
    th = st[S_THETA]
    c = math.cos(th)
    s = math.sin(th)
    k = int(pr[P_K])
    m = pts.shape[0]
    length = arc[m - 1]
    spacing = pr[P_SPACING]
    wp_scale = pr[P_WP_SCALE]
    j = int(st[S_SEG])
    for i in range(k):
        target = st[S_ARC] + (i + 1) * spacing
        if target >= length:
            qx = pts[m - 1, 0]
            qy = pts[m - 1, 1]
        else:
            while j < m - 2 and arc[j + 1] < target:
                j += 1
            seg_len = arc[j + 1] - arc[j]
            u = 0.0 if seg_len <= 0.0 else (target - arc[j]) / seg_len
            qx = pts[j, 0] + u * (pts[j + 1, 0] - pts[j, 0])
            qy = pts[j, 1] + u * (pts[j + 1, 1] - pts[j, 1])
        _put_vector(obs, 2 * i, qx - x, qy - y, c, s, wp_scale)
    n = rays.shape[0]
    max_range = pr[P_LIDAR_RANGE]
    res = pr[P_RES]
    ox = pr[P_OX]
    oy = pr[P_OY]
    base = 2 * k
    bounds = agent_bounds(agents)
    near = np.empty(agents.shape[0], np.int64)
    n_near = agents_within(agents, bounds, x, y, max_range, near)
    for i in range(n):
        dx = c * rays[i, 0] - s * rays[i, 1]
        dy = s * rays[i, 0] + c * rays[i, 1]
        d = cast_ray(x, y, dx, dy, max_range, occ, clearance, res, ox, oy)
        if n_near:
            d = ray_to_agents_among(x, y, dx, dy, agents, bounds, near, n_near, d)
        ranges[i] = d
        obs[base + i] = d / max_range
    base += n
    obs[base] = min(max(st[S_V] / pr[P_VMAX], 0.0), 1.0)
    obs[base + 1] = min(max(st[S_W] / pr[P_WMAX], -1.0), 1.0)
    _put_vector(obs, base + 2, pts[m - 1, 0] - x, pts[m - 1, 1] - y, c, s, pr[P_GOAL_SCALE])
    obs[base + 4] = min(max(st[S_CROSS] / pr[P_CROSS_SCALE], -1.0), 1.0)


@njit(cache=True, nogil=True)
def start(st, pr, occ, clearance, pts, arc, rays, obs, ranges, agents):  # pragma: no cover
    """Begin an episode from the pose already in ``st``: project, observe, return a status
    (COLLIDED when the start pose already overlaps an obstacle or an agent). Also used
    to re-project the robot on a new reference path."""
    seg, s_arc, cross = project(st[S_X], st[S_Y], pts, arc, 0, 0.0, math.inf)
    st[S_SEG] = seg
    st[S_ARC] = s_arc
    st[S_CROSS] = cross
    m = pts.shape[0]
    st[S_GOAL_DIST] = math.hypot(pts[m - 1, 0] - st[S_X], pts[m - 1, 1] - st[S_Y])
    observe(st, pr, occ, clearance, pts, arc, rays, obs, ranges, agents)
    if collides(st[S_X], st[S_Y], pr[P_RADIUS], occ, clearance, pr[P_RES], pr[P_OX], pr[P_OY]):
        return COLLIDED
    hit = hits_agent(st[S_X], st[S_Y], pr[P_RADIUS], agents)
    st[S_AGENT_HIT] = hit + 1
    if hit >= 0:
        return COLLIDED
    return RUNNING


@njit(cache=True, nogil=True)
def step(st, act, pr, occ, clearance, pts, arc, rays, obs, ranges, terms, agents, rpts,
         rpause):  # pragma: no cover - compiled
    """One control period: returns RUNNING, ARRIVED, COLLIDED or BAD_ACTION (a non-finite
    action; nothing is changed then). Actions are clipped to [-1, 1]; a third element of
    ``act``, when present, is a reverse speed [m/s] taken off the commanded one. The agents move
    first (seeing the robot where it was), then the robot."""
    a0 = act[0]
    a1 = act[1]
    if not (math.isfinite(a0) and math.isfinite(a1)):
        return BAD_ACTION
    a0 = min(max(a0, -1.0), 1.0)
    a1 = min(max(a1, -1.0), 1.0)
    dt = pr[P_DT]
    if agents.shape[0]:
        move_agents(agents, rpts, rpause, st[S_X], st[S_Y], pr[P_RADIUS], dt)
    # Speed and turn rate follow the command within the acceleration limits.
    v_cmd = 0.5 * (a0 + 1.0) * pr[P_VMAX]
    if act.shape[0] > 2:  # a reverse speed [m/s] (the navigation stack backing up)
        v_cmd -= act[2]
    w_cmd = a1 * pr[P_WMAX]
    dv_max = pr[P_ACC] * dt
    dw_max = pr[P_ANG_ACC] * dt
    v = st[S_V] + min(max(v_cmd - st[S_V], -dv_max), dv_max)
    w = st[S_W] + min(max(w_cmd - st[S_W], -dw_max), dw_max)
    # Exact unicycle motion over dt at constant (v, w).
    th = st[S_THETA]
    th1 = th + w * dt
    if abs(w) > 1e-9:
        x = st[S_X] + v / w * (math.sin(th1) - math.sin(th))
        y = st[S_Y] - v / w * (math.cos(th1) - math.cos(th))
    else:
        x = st[S_X] + v * dt * math.cos(th)
        y = st[S_Y] + v * dt * math.sin(th)
    if th1 > math.pi:
        th1 -= 2.0 * math.pi
    elif th1 <= -math.pi:
        th1 += 2.0 * math.pi
    st[S_X] = x
    st[S_Y] = y
    st[S_THETA] = th1
    st[S_V] = v
    st[S_W] = w
    # Progress along and distance from the reference path.
    old_arc = st[S_ARC]
    seg, s_arc, cross = project(x, y, pts, arc, int(st[S_SEG]), pr[P_WINDOW_BACK],
                                pr[P_WINDOW_AHEAD])
    st[S_SEG] = seg
    st[S_ARC] = s_arc
    st[S_CROSS] = cross
    m = pts.shape[0]
    goal_dist = math.hypot(pts[m - 1, 0] - x, pts[m - 1, 1] - y)
    st[S_GOAL_DIST] = goal_dist
    status = RUNNING
    hit = hits_agent(x, y, pr[P_RADIUS], agents) if agents.shape[0] else -1
    st[S_AGENT_HIT] = hit + 1
    if hit >= 0 or collides(x, y, pr[P_RADIUS], occ, clearance, pr[P_RES], pr[P_OX], pr[P_OY]):
        status = COLLIDED
    elif goal_dist <= pr[P_GOAL_TOL]:
        status = ARRIVED
    gain = s_arc - old_arc
    terms[T_PROGRESS] = pr[P_W_PROGRESS] * gain
    terms[T_CROSS] = -pr[P_W_CROSS] * min(abs(cross), pr[P_CROSS_SCALE])
    terms[T_TIME] = -pr[P_W_TIME]
    terms[T_GOAL] = pr[P_GOAL_REWARD] if status == ARRIVED else 0.0
    terms[T_COLLISION] = -pr[P_COLLISION_PENALTY] if status == COLLIDED else 0.0
    terms[T_TOTAL] = (terms[T_PROGRESS] + terms[T_CROSS] + terms[T_TIME] + terms[T_GOAL]
                      + terms[T_COLLISION])
    terms[T_ARC_GAIN] = gain
    terms[T_CROSS_ERROR] = cross
    terms[T_GOAL_DIST] = goal_dist
    observe(st, pr, occ, clearance, pts, arc, rays, obs, ranges, agents)
    return status

