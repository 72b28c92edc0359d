"""The ``Coordinator`` API of ``"mapf"``: directives, registry, seeding, bad input."""

from __future__ import annotations

import numpy as np
import pytest
from kinematic_sim import KinematicSim

from mlb_nav_env.fleet.coordination import (
    COORDINATORS,
    CoordinationError,
    Coordinator,
    CoordinatorSpec,
    Directives,
    FleetMap,
    MAPFCoordinator,
    make_coordinator,
    register_coordinator,
)


def two_rooms() -> FleetMap:
    """A 6 m x 4 m room and, walled off, a 2 m x 4 m one (0.05 m cells)."""
    b = np.zeros((80, 170), bool)
    b[[0, -1], :] = True
    b[:, [0, -1]] = True
    b[:, 120:125] = True
    return FleetMap(b, 0.05, (0.0, 0.0), 0.3)


@pytest.fixture
def ready():
    fm = two_rooms()
    c = make_coordinator("mapf")
    g = c.prepare(fm)
    starts = g.centres[[0, 5, 10]]
    c.reset(fm, starts, np.random.default_rng(0))
    return c, fm, starts


def test_directives_form_and_cheap_idle_ticks(ready):
    c, _fm, starts = ready
    assert isinstance(c, Coordinator) and c.name == "mapf"
    d = c.update(starts, 0.0)
    assert isinstance(d, Directives)
    assert d.hold.dtype == np.bool_ and d.hold.shape == (3,) and d.hold.all()
    assert d.waiting_for.dtype == np.int64 and (d.waiting_for == -1).all()
    assert d.planning_ms == 0.0  # no goal: nothing planned
    for i, w in enumerate(d.waypoints):
        assert w.dtype == np.float64 and w.shape == (1, 2)
        assert np.array_equal(w[0], starts[i])
    c.set_goal(0, c.grid.centres[20])
    d = c.update(starts, 0.1)
    assert d.planning_ms > 0 and not d.hold[0]
    assert len(d.waypoints[0]) >= 2
    steps = np.diff(d.waypoints[0], axis=0)
    assert np.allclose(np.hypot(steps[:, 0], steps[:, 1]), c.grid.size)
    # one batch of coarse steps planned, each a step closer to the goal (BFS distance)
    path = c.planned_path(0)
    row = c._oracle.row(20)
    d_goal = [row[c.grid.vertex_of(p)] for p in path]
    assert len(path) == min(c.options.batch, d_goal[0]) + 1
    assert np.all(np.diff(d_goal) == -1)


def test_a_robot_reaches_its_goal_and_parks(ready):
    c, _fm, starts = ready
    goal = c.grid.centres[23]
    c.set_goal(1, goal)
    pos = starts.copy()
    for _ in range(200):
        d = c.update(pos, 0.0)
        w = d.waypoints[1]
        pos[1] = w[1] if len(w) > 1 else w[0]
        if np.array_equal(pos[1], goal):
            break
    assert np.array_equal(pos[1], goal)
    c.set_goal(1, None)
    d = c.update(pos, 0.0)
    assert d.hold[1] and np.array_equal(d.waypoints[1][0], goal)


def test_seeding_gives_the_same_episode():
    fm = two_rooms()

    def run(seed):
        c = make_coordinator("mapf")
        sim = KinematicSim(c, fm, 6, seed)
        trace = []
        orig = c.update

        def update(p, t):
            d = orig(p, t)
            trace.append(np.concatenate(d.waypoints).round(9).tobytes())
            return d

        c.update = update
        rep = sim.run(20.0)
        return trace, rep.completions.tolist()

    a, b, other = run(3), run(3), run(4)
    assert a == b
    assert a != other


def test_registry():
    assert "mapf" in COORDINATORS
    assert isinstance(make_coordinator("mapf", cell_size=0.9, horizon=8), MAPFCoordinator)
    with pytest.raises(CoordinationError, match=r"unknown coordinator .nope.; known: .*mapf"):
        make_coordinator("nope")
    with pytest.raises(CoordinationError, match="bad option"):
        make_coordinator("mapf", cell_sise=0.9)
    for bad, match in [({"horizon": 0}, "horizon"), ({"batch": 20}, "batch"),
                       ({"oracle": "astar"}, "oracle"), ({"rotation_retries": -1},
                                                          "rotation_retries")]:
        with pytest.raises(CoordinationError, match=match):
            make_coordinator("mapf", **bad)
    spec = register_coordinator(CoordinatorSpec("mapf_wide", lambda **o: MAPFCoordinator(
        cell_size=1.0, **o), "mapf on 1 m cells"))
    try:
        assert make_coordinator("mapf_wide").options.cell_size == 1.0
    finally:
        COORDINATORS.pop(spec.name)
    with pytest.raises(CoordinationError, match="CoordinatorSpec"):
        register_coordinator("mapf")


def test_bad_reset_input():
    fm = two_rooms()
    c = make_coordinator("mapf")
    with pytest.raises(CoordinationError, match="reset"):
        c.update(np.zeros((1, 2)), 0.0)
    with pytest.raises(CoordinationError, match="reset"):
        c.snap((1.0, 1.0))
    g = c.prepare(fm)
    rng = np.random.default_rng(0)
    with pytest.raises(CoordinationError, match="reset"):
        c.set_goal(0, g.centres[0])
    with pytest.raises(CoordinationError, match="off the coarse graph"):
        c.reset(fm, [[6.6, 2.0]], rng)  # the small room is not in the graph
    with pytest.raises(CoordinationError, match="off the coarse graph"):
        c.reset(fm, [[-1.0, 2.0]], rng)
    with pytest.raises(CoordinationError, match="from the centre"):
        c.reset(fm, [g.centres[0] + (0.2, 0.0)], rng)
    with pytest.raises(CoordinationError, match=r"robots \[0, 2\] are in one coarse cell"):
        c.reset(fm, [g.centres[0], g.centres[1], g.centres[0] + 0.05], rng)
    with pytest.raises(CoordinationError, match="shape"):
        c.reset(fm, np.zeros((2, 3)), rng)
    with pytest.raises(CoordinationError, match="shape"):
        c.reset(fm, [[np.nan, 1.0]], rng)
    with pytest.raises(CoordinationError, match="Generator"):
        c.reset(fm, [g.centres[0]], 0)
    with pytest.raises(CoordinationError, match="FleetMap"):
        c.reset(fm.blocked, [g.centres[0]], rng)


def test_bad_goals_and_positions(ready):
    c, _fm, starts = ready
    with pytest.raises(CoordinationError, match="off the coarse graph"):
        c.set_goal(0, (7.0, 2.0))  # in the walled-off room: unreachable
    with pytest.raises(CoordinationError, match="robot must be an int"):
        c.set_goal(3, c.grid.centres[1])
    with pytest.raises(CoordinationError, match="robot must be an int"):
        c.set_goal(True, c.grid.centres[1])
    with pytest.raises(CoordinationError, match="position"):
        c.set_goal(0, (1.0, 2.0, 3.0))
    with pytest.raises(CoordinationError, match=r"\(3, 2\)"):
        c.update(starts[:2], 0.0)
    assert c.cell_of((7.0, 2.0)) is None
    assert c.cell_of(starts[0]) == tuple(c.grid.graph.cells[0])
    assert np.array_equal(c.snap((7.0, 2.0)), c.snap(c.snap((7.0, 2.0))))


def test_a_shared_goal_goes_to_the_nearer_robot_and_the_other_waits_beside_it(ready):
    c, _fm, starts = ready
    g = c.grid
    goal = g.centres[12]
    row = c._oracle.row(12)
    d0, d2 = (row[g.vertex_of(starts[i])] for i in (0, 2))
    assert d0 != d2
    first, second = (0, 2) if d0 < d2 else (2, 0)
    c.set_goal(second, goal)  # asked first, but farther
    c.set_goal(first, goal)
    pos = starts.copy()

    def drive(ticks):
        for _ in range(ticks):
            d = c.update(pos, 0.0)
            for i, w in enumerate(d.waypoints):
                pos[i] = w[1] if len(w) > 1 else w[0]
        return d

    d = drive(60)
    assert np.array_equal(pos[first], goal)  # the owner is on the goal and stays
    assert row[g.vertex_of(pos[second])] == 1  # the other waits on a neighbour of it
    assert d.hold[second] and d.waiting_for[second] == first
    c.set_goal(first, None)  # the owner is done (parks): the goal passes on
    drive(60)
    assert np.array_equal(pos[second], goal)
    assert not np.array_equal(pos[first], goal)


def long_room() -> FleetMap:
    """A 26 m x 5 m room (0.05 m cells): 31 x 3 coarse cells of 0.8 m."""
    b = np.zeros((100, 520), bool)
    b[[0, -1], :] = True
    b[:, [0, -1]] = True
    return FleetMap(b, 0.05, (0.0, 0.0), 0.3)


def test_a_robot_that_stops_does_not_stop_the_plan_of_the_others():
    # N = 10 with 10 people, seed 1000: one robot stopped for a person; once the plan
    # was `horizon` steps ahead of it, nothing more was planned and every other robot
    # stood with nothing released. A stalled robot is now pinned.
    fm = long_room()
    c = make_coordinator("mapf", offset=(0.0, 0.0))
    g = c.prepare(fm)
    cols = np.round(g.centres[:, 0] / g.size).astype(int)
    rows = np.round(g.centres[:, 1] / g.size).astype(int)

    def cell(col, row):
        return int(np.flatnonzero((cols == col) & (rows == row))[0])

    start = [cell(cols.min(), rows.min()), cell(cols.min(), rows.max())]
    goal0, goal1 = cell(cols.max(), rows.min()), cell(cols.max(), rows.max())
    pos = g.centres[start].copy()
    c.reset(fm, pos, np.random.default_rng(0))
    c.set_goal(0, g.centres[goal0])  # robot 0 never drives its plan
    c.set_goal(1, g.centres[goal1])
    row = c._oracle.row(goal1)
    assert row[start[1]] > c.options.horizon + c.options.batch
    t = 0.0
    for _ in range(3 * int(row[start[1]])):
        d = c.update(pos, t)
        w = d.waypoints[1]
        pos[1] = w[1] if len(w) > 1 else w[0]  # one cell a second
        t += 1.0
        assert len(c.adg.chain(0)) - 1 <= c.options.horizon + c.options.batch
        if g.vertex_of(pos[1]) == goal1:
            break
    assert g.vertex_of(pos[1]) == goal1
    assert c._pinned[0] and not c._pinned[1]
    # robot 0 drives what it has, is unpinned and gets the rest of its way planned
    for _ in range(4 * int(c._oracle.row(goal0)[start[0]])):
        d = c.update(pos, t)
        w = d.waypoints[0]
        pos[0] = w[1] if len(w) > 1 else w[0]
        t += 1.0
        if g.vertex_of(pos[0]) == goal0:
            break
    assert g.vertex_of(pos[0]) == goal0


def test_stall_option():
    with pytest.raises(CoordinationError, match="stall"):
        make_coordinator("mapf", stall=0)


def test_a_goal_passes_to_an_asker_much_nearer_than_its_owner():
    # N = 10, seed 1005: two tasks with one pick spot; the robot beside it waited 33 s
    # while the owner (who had asked first) drove there from 12 m away.
    fm = long_room()
    c = make_coordinator("mapf", offset=(0.0, 0.0))
    g = c.prepare(fm)
    ys = np.unique(g.centres[:, 1])
    lane = np.flatnonzero(g.centres[:, 1] == ys[len(ys) // 2])  # the middle row
    lane = lane[np.argsort(g.centres[lane, 0])]
    far, near, goal = int(lane[0]), int(lane[-2]), int(lane[-1])
    pos = g.centres[[far, near]].copy()
    c.reset(fm, pos, np.random.default_rng(0))
    c.set_goal(0, g.centres[goal])  # the far robot asks first and owns the goal
    d = c.update(pos, 0.0)
    assert c._goal_owner[0] == 0
    c.set_goal(1, g.centres[goal])  # the near one asks: the goal passes to it
    t = 0.0
    for _ in range(10):
        t += 1.0
        d = c.update(pos, t)
        for i, w in enumerate(d.waypoints):
            pos[i] = w[1] if len(w) > 1 else w[0]
    assert c._goal_owner[1] == 1 and g.vertex_of(pos[1]) == goal
    assert d.waiting_for[0] == 1 or g.vertex_of(pos[0]) != goal


def test_robots_keep_out_of_where_people_drive_and_leave_it():
    # A person's way across the long room (a capsule) closes a band of cells: a robot
    # driving through the room stops before it, one inside it leaves it, and once the
    # person has passed the first one gets to its goal.
    fm = long_room()
    c = make_coordinator("mapf", offset=(0.0, 0.0))
    g = c.prepare(fm)
    xs, ys = g.centres[:, 0], g.centres[:, 1]
    left = int(np.flatnonzero((xs == xs.min()) & (ys == ys.min()))[0])
    right = int(np.flatnonzero((xs == xs.max()) & (ys == ys.min()))[0])
    mid_x = float(np.median(np.unique(xs)))
    inside = int(np.flatnonzero((np.abs(xs - mid_x) < 1e-9) & (ys == ys.max()))[0])
    pos = g.centres[[left, inside]].copy()
    c.reset(fm, pos, np.random.default_rng(0))
    c.set_goal(0, g.centres[right])
    person = np.array([[mid_x, 0.0, mid_x, 5.0, 0.3]])
    c.keep_out(person, np.ones(2, bool))
    band = np.abs(xs - mid_x) < 0.3 + 0.3 + g.tolerance
    # closed: the centres within the radii and the tolerance of the person's way
    assert np.array_equal(c._closed, band) and band[inside]
    assert len(np.unique(ys[band])) == len(np.unique(ys))  # across the whole room
    t = 0.0
    for _ in range(60):
        d = c.update(pos, t)
        for i, w in enumerate(d.waypoints):
            pos[i] = w[1] if len(w) > 1 else w[0]
            if i == 0:  # nothing released into the band
                assert not band[[g.vertex_of(p) for p in w]].any()
        t += 1.0
    assert not band[g.vertex_of(pos[1])]  # the one inside left it
    assert g.vertex_of(pos[0]) != right
    c.keep_out(None, np.zeros(2, bool))  # the person has passed
    for _ in range(80):
        d = c.update(pos, t)
        w = d.waypoints[0]
        pos[0] = w[1] if len(w) > 1 else w[0]
        t += 1.0
    assert g.vertex_of(pos[0]) == right


def test_keep_out_bad_input():
    fm = long_room()
    c = make_coordinator("mapf", offset=(0.0, 0.0))
    g = c.prepare(fm)
    with pytest.raises(CoordinationError, match="reset"):
        c.keep_out(None)
    c.reset(fm, g.centres[[0]], np.random.default_rng(0))
    with pytest.raises(CoordinationError, match="capsules"):
        c.keep_out(np.zeros((1, 4)))
    with pytest.raises(CoordinationError, match="capsules"):
        c.keep_out(np.array([[0.0, 0.0, 1.0, 1.0, -0.1]]))
    with pytest.raises(CoordinationError, match="at_rest"):
        c.keep_out(None, np.zeros(3, bool))


def _rect_gap(p, rect):
    """Distance from points p (K, 2) to the rectangle (x, y, heading, hl, hw), sampled:
    the nearest of 2,601 points on and inside it."""
    x, y, th, hl, hw = rect
    u, v = np.meshgrid(np.linspace(-hl, hl, 51), np.linspace(-hw, hw, 51))
    c, s = np.cos(th), np.sin(th)
    q = np.stack([x + c * u - s * v, y + s * u + c * v], -1).reshape(-1, 2)
    return np.hypot(p[:, None, 0] - q[None, :, 0], p[:, None, 1] - q[None, :, 1]).min(1)


def test_robots_leave_a_closed_area_around_an_agents_body_not_through_it():
    # N = 10, 10 people, seed 1015: a robot standing within reach of a stopped forklift's
    # corners (so that the forklift could not turn) was planned out of the closed cells
    # through the forklift's side, and stopped there for good. Cells under a body are
    # blocked: nobody is planned into them, and the way out goes around them.
    fm = long_room()
    c = make_coordinator("mapf", offset=(0.0, 0.0))
    g = c.prepare(fm)
    xs, ys = g.centres[:, 0], g.centres[:, 1]
    mid_x = float(np.median(np.unique(xs)))
    col = np.unique(xs)
    k = int(np.searchsorted(col, mid_x))
    row = np.unique(ys)
    start = int(np.flatnonzero((xs == col[k]) & (ys == row[1]))[0])  # the middle row
    pos = g.centres[[start]].copy()
    c.reset(fm, pos, np.random.default_rng(0))
    # closed: the 4 rows of columns k - 4 .. k + 1; the nearest open cell is 2 steps
    # east, through the body on the two middle rows of column k + 1 (around it: 3)
    way = np.array([[col[k - 3], row[1] + 0.4, col[k + 1] - 0.45, row[1] + 0.4, 0.9]])
    body = np.array([[col[k + 1], row[1] + 0.4, 0.0, 0.3, 0.5]])
    c.keep_out(way, np.ones(1, bool), body)
    gap = _rect_gap(g.centres, body[0])
    want = gap < 0.3 + g.tolerance
    near = np.abs(gap - (0.3 + g.tolerance)) < 0.03  # the sampling's resolution
    assert np.array_equal(c._blocked[~near], want[~near]) and want.any()
    assert not c._blocked[start] and c._closed[start]
    assert c._closed[(xs == col[k]) | (xs == col[k + 1])].all()
    assert not c._closed[xs == col[k + 2]].any()
    t = 0.0
    for _ in range(30):
        d = c.update(pos, t)
        w = d.waypoints[0]
        assert not c._blocked[[g.vertex_of(p) for p in w]].any()
        pos[0] = w[1] if len(w) > 1 else w[0]
        t += 1.0
    assert not c._closed[g.vertex_of(pos[0])]  # it left, around the body
    assert pos[0, 0] > col[k + 1]
    with pytest.raises(CoordinationError, match="solid"):
        c.keep_out(None, None, np.zeros((1, 4)))
