"""Compiled kernels of the moving agents (private; numba only).

An agent is a disc (a person) or an oriented rectangle (a forklift) that drives a closed
route of straight segments: it turns on the spot at each vertex, waits there for the
vertex's pause, then drives the next segment at its cruise speed. It stops while the
robot stands in its way (within ``STOP_GAP`` ahead of its front); kept waiting for
``GIVE_WAY`` seconds, it turns back along its route (a forklift reverses, without
turning). A forklift does not turn while the robot is within reach of its corners.
Agents are seen by the lidar (rays hit their outlines exactly) and a robot overlapping
one has collided.

The slots ``A_*`` name the columns of the (N, N_AGENT) float64 agent array;
:mod:`mlb_nav_env.agents` fills it.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

A_X = 0
A_Y = 1
A_THETA = 2
A_SHAPE = 3  # SHAPE_DISC or SHAPE_RECT
A_HALF_LENGTH = 4  # [m] radius of a disc; half the length of a rectangle (along heading)
A_HALF_WIDTH = 5  # [m] radius of a disc; half the width of a rectangle
A_SPEED = 6  # [m/s] cruise speed
A_V = 7  # [m/s] speed now
A_SEG = 8  # index into the route points of the segment's first vertex
A_S = 9  # [m] distance driven along the segment
A_WAIT = 10  # [s] of pause left at the vertex
A_ROUTE_START = 11  # first route point of this agent
A_ROUTE_END = 12  # last route point of this agent (the route is closed: same as the first)
A_DIR = 13  # +1: along the route, -1: back along it
A_BLOCKED = 14  # [s] the agent has waited for the robot
A_BACKWARDS = 15  # 1: a forklift reversing (heading opposite to its way)
N_AGENT = 16

SHAPE_DISC = 0.0
SHAPE_RECT = 1.0

TURN_RATE = 1.5  # [rad/s] agents turn on the spot at this rate
STOP_GAP = 0.8  # [m] agents stop while the robot's disc is this close ahead of their front
GIVE_WAY = 2.0  # [s] an agent kept waiting this long by the robot turns back along its route
_ALIGNED = 0.02  # [rad] closer headings are snapped (the corners move 2 cm at most)
_TURN_MARGIN = 0.02  # [m] a turning rectangle stays inside its bounding circle
_SIDE_MARGIN = 0.1  # [m] beyond their half-width, to each side, that counts as "ahead"


@njit(cache=True, nogil=True)
def _wrap(a):  # pragma: no cover - compiled
    a = (a + math.pi) % (2.0 * math.pi) - math.pi  # into [-pi, pi)
    return a


@njit(cache=True, nogil=True)
def _turn_back(a, nxt, way, length):  # pragma: no cover - compiled
    """Go back the way it came: the same segment, the other way (rounded at the route's
    ends next time). A forklift reverses (keeps its heading); a person turns."""
    a[A_BLOCKED] = 0.0
    a[A_SEG] = nxt
    a[A_DIR] = -way
    a[A_S] = max(length - a[A_S], 0.0)
    if a[A_SHAPE] != SHAPE_DISC:
        a[A_BACKWARDS] = 1.0 - a[A_BACKWARDS]


@njit(cache=True, nogil=True)
def move_agents(agents, rpts, rpause, rx, ry, rr, dt):  # pragma: no cover - compiled
    """Advance every agent by ``dt`` [s]; the robot is the disc (rx, ry, rr)."""
    for i in range(agents.shape[0]):
        a = agents[i]
        a[A_V] = 0.0
        if a[A_WAIT] > 0.0:
            a[A_WAIT] = max(a[A_WAIT] - dt, 0.0)
            continue
        seg = int(a[A_SEG])
        way = int(a[A_DIR])
        if way > 0 and seg >= int(a[A_ROUTE_END]):  # round the closed route
            seg = int(a[A_ROUTE_START])
        elif way < 0 and seg <= int(a[A_ROUTE_START]):
            seg = int(a[A_ROUTE_END])
        a[A_SEG] = seg
        nxt = seg + way
        x0 = rpts[seg, 0]
        y0 = rpts[seg, 1]
        ex = rpts[nxt, 0] - x0
        ey = rpts[nxt, 1] - y0
        length = math.hypot(ex, ey)
        travel = math.atan2(ey, ex)
        if length > 1e-9:
            err = _wrap(travel + math.pi * a[A_BACKWARDS] - a[A_THETA])
            turn = TURN_RATE * dt
            if abs(err) <= _ALIGNED:
                a[A_THETA] = _wrap(a[A_THETA] + err)
            else:  # turn on the spot first, unless the robot is too close
                if a[A_SHAPE] == SHAPE_DISC or math.hypot(rx - a[A_X], ry - a[A_Y]) > (
                    math.hypot(a[A_HALF_LENGTH], a[A_HALF_WIDTH]) + rr + _TURN_MARGIN
                ):
                    a[A_THETA] = _wrap(a[A_THETA] + min(max(err, -turn), turn))
                    a[A_BLOCKED] = 0.0
                else:
                    a[A_BLOCKED] += dt
                    if a[A_BLOCKED] >= GIVE_WAY - 1e-9:
                        _turn_back(a, nxt, way, length)
                continue
        # Stop while the robot is in the way; after GIVE_WAY seconds turn back.
        c = math.cos(travel)
        s = math.sin(travel)
        fx = c * (rx - a[A_X]) + s * (ry - a[A_Y])
        fy = -s * (rx - a[A_X]) + c * (ry - a[A_Y])
        if 0.0 < fx < a[A_HALF_LENGTH] + STOP_GAP + rr and abs(fy) < (
            a[A_HALF_WIDTH] + rr + _SIDE_MARGIN
        ):
            a[A_BLOCKED] += dt
            if a[A_BLOCKED] >= GIVE_WAY - 1e-9:
                _turn_back(a, nxt, way, length)
            continue
        a[A_BLOCKED] = 0.0
        a[A_V] = a[A_SPEED]
        s_new = a[A_S] + a[A_SPEED] * dt
        if s_new >= length:  # reach the vertex, stop there: pause, then turn
            seg = nxt
            a[A_SEG] = seg
            a[A_S] = 0.0
            a[A_X] = rpts[seg, 0]
            a[A_Y] = rpts[seg, 1]
            a[A_WAIT] = rpause[seg]
            if a[A_WAIT] > 0.0:
                a[A_BACKWARDS] = 0.0  # at a destination it turns to face its way
        else:
            a[A_S] = s_new
            a[A_X] = x0 + ex * (s_new / length)
            a[A_Y] = y0 + ey * (s_new / length)


@njit(cache=True, nogil=True)
def disc_overlaps_agent(x, y, r, a):  # pragma: no cover - compiled
    """True when the disc (x, y, r) overlaps agent row ``a`` (touching is not overlap)."""
    dx = x - a[A_X]
    dy = y - a[A_Y]
    if a[A_SHAPE] == SHAPE_DISC:
        rad = a[A_HALF_LENGTH] + r
        return dx * dx + dy * dy < rad * rad
    c = math.cos(a[A_THETA])
    s = math.sin(a[A_THETA])
    lx = c * dx + s * dy
    ly = -s * dx + c * dy
    qx = min(max(lx, -a[A_HALF_LENGTH]), a[A_HALF_LENGTH]) - lx
    qy = min(max(ly, -a[A_HALF_WIDTH]), a[A_HALF_WIDTH]) - ly
    return qx * qx + qy * qy < r * r


@njit(cache=True, nogil=True)
def hits_agent(x, y, r, agents):  # pragma: no cover - compiled
    """Index of the first agent the disc (x, y, r) overlaps, or -1."""
    for i in range(agents.shape[0]):
        if disc_overlaps_agent(x, y, r, agents[i]):
            return i
    return -1


@njit(cache=True, nogil=True)
def ray_to_agent(x, y, dx, dy, a):  # pragma: no cover - compiled
    """Distance along the unit ray (x, y) + t (dx, dy), t >= 0, to agent ``a``'s outline
    (0 from inside), or inf."""
    ox = x - a[A_X]
    oy = y - a[A_Y]
    if a[A_SHAPE] == SHAPE_DISC:
        rad = a[A_HALF_LENGTH]
        b = ox * dx + oy * dy
        cc = ox * ox + oy * oy - rad * rad
        if cc <= 0.0:
            return 0.0
        disc = b * b - cc
        if disc < 0.0 or b > 0.0:
            return math.inf
        return -b - math.sqrt(disc)
    c = math.cos(a[A_THETA])
    s = math.sin(a[A_THETA])
    px = c * ox + s * oy  # the ray in the rectangle's frame
    py = -s * ox + c * oy
    vx = c * dx + s * dy
    vy = -s * dx + c * dy
    t0 = 0.0
    t1 = math.inf
    for k in range(2):
        p = px if k == 0 else py
        v = vx if k == 0 else vy
        h = a[A_HALF_LENGTH] if k == 0 else a[A_HALF_WIDTH]
        if abs(v) < 1e-15:
            if p < -h or p > h:
                return math.inf
            continue
        ta = (-h - p) / v
        tb = (h - p) / v
        if ta > tb:
            ta, tb = tb, ta
        t0 = max(t0, ta)
        t1 = min(t1, tb)
        if t0 > t1:
            return math.inf
    return t0


@njit(cache=True, nogil=True)
def ray_to_agents(x, y, dx, dy, agents, limit):  # pragma: no cover - compiled
    """min(limit, the distance to the nearest agent along the ray)."""
    best = limit
    for i in range(agents.shape[0]):
        a = agents[i]
        t = _ray_to_bounded(x, y, dx, dy, a, math.hypot(a[A_HALF_LENGTH], a[A_HALF_WIDTH]),
                            best)
        if t < best:
            best = t
    return best


@njit(cache=True, nogil=True)
def agent_bounds(agents):  # pragma: no cover - compiled
    """The radius [m] of each agent's bounding circle."""
    out = np.empty(agents.shape[0])
    for i in range(agents.shape[0]):
        out[i] = math.hypot(agents[i, A_HALF_LENGTH], agents[i, A_HALF_WIDTH])
    return out


@njit(cache=True, nogil=True)
def agents_within(agents, bounds, x, y, reach, near):  # pragma: no cover - compiled
    """Write to ``near`` the indices of the agents any ray from (x, y) of length ``reach``
    [m] could reach (their bounding circle's nearest point closer than ``reach`` plus a
    centimetre, against rounding); returns their count."""
    n = 0
    for i in range(agents.shape[0]):
        if math.hypot(agents[i, A_X] - x, agents[i, A_Y] - y) - bounds[i] <= reach + 0.01:
            near[n] = i
            n += 1
    return n


@njit(cache=True, nogil=True)
def ray_to_agents_among(x, y, dx, dy, agents, bounds, near, n_near,
                        limit):  # pragma: no cover - compiled
    """:func:`ray_to_agents` over the agents ``near[:n_near]`` only (those the ray can
    reach within ``limit``: :func:`agents_within`), with their :func:`agent_bounds`."""
    best = limit
    for j in range(n_near):
        i = near[j]
        t = _ray_to_bounded(x, y, dx, dy, agents[i], bounds[i], best)
        if t < best:
            best = t
    return best


@njit(cache=True, nogil=True, inline="always")
def _ray_to_bounded(x, y, dx, dy, a, bound, best):  # pragma: no cover - compiled
    """:func:`ray_to_agent` of agent row ``a``, or inf at once when its bounding circle
    (radius ``bound``) lies behind the ray, beside it or beyond ``best``."""
    ox = a[A_X] - x
    oy = a[A_Y] - y
    along = ox * dx + oy * dy
    if along + bound < 0.0 or along - bound > best:
        return math.inf
    across = ox * dy - oy * dx
    if abs(across) > bound:
        return math.inf
    return ray_to_agent(x, y, dx, dy, a)


@njit(cache=True, nogil=True)
def footprint_capacity(agents, pad, res):  # pragma: no cover - compiled
    """Rows enough for :func:`footprints_into` of these agents (their sizes)."""
    total = 0
    for i in range(agents.shape[0]):
        a = agents[i]
        side = 2.0 * (math.hypot(a[A_HALF_LENGTH], a[A_HALF_WIDTH]) + pad) / res + 2.0
        total += int(side * side) + 1
    return total


@njit(cache=True, nogil=True)
def footprints_into(agents, pad, res, ox, oy, h, w, out):  # pragma: no cover - compiled
    """:func:`footprints` written to the first rows of ``out`` (at least
    :func:`footprint_capacity` rows); returns their count."""
    n = 0
    for i in range(agents.shape[0]):
        a = agents[i]
        x = a[A_X]
        y = a[A_Y]
        bound = math.hypot(a[A_HALF_LENGTH], a[A_HALF_WIDTH]) + pad
        c0 = max(math.floor((x - bound - ox) / res), 0)
        c1 = min(math.ceil((x + bound - ox) / res), w)
        r0 = max(math.floor((y - bound - oy) / res), 0)
        r1 = min(math.ceil((y + bound - oy) / res), h)
        c = math.cos(a[A_THETA])
        s = math.sin(a[A_THETA])
        for r in range(r0, r1):
            dy = oy + (r + 0.5) * res - y
            for col in range(c0, c1):
                dx = ox + (col + 0.5) * res - x
                if a[A_SHAPE] == SHAPE_DISC:
                    inside = dx * dx + dy * dy <= (a[A_HALF_LENGTH] + pad) ** 2
                else:
                    lx = max(abs(c * dx + s * dy) - a[A_HALF_LENGTH], 0.0)
                    ly = max(abs(-s * dx + c * dy) - a[A_HALF_WIDTH], 0.0)
                    inside = lx * lx + ly * ly <= pad * pad
                if inside:
                    out[n, 0] = r
                    out[n, 1] = col
                    n += 1
    return n


@njit(cache=True, nogil=True)
def footprints(agents, pad, res, ox, oy, h, w):  # pragma: no cover - compiled
    """(row, col) of every in-grid cell whose centre lies within ``pad`` [m] of an agent's
    footprint (several agents may list a cell twice), as an (n, 2) int64 array."""
    out = np.empty((footprint_capacity(agents, pad, res), 2), dtype=np.int64)
    n = footprints_into(agents, pad, res, ox, oy, h, w, out)
    return out[:n]
