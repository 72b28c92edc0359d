"""People and forklifts in the fleet: each agent stops for the robot in its lane (not
only for the nearest robot), where agents drive next (the keep-out of "mapf"), and a
fleet among people and forklifts under "mapf"."""

from __future__ import annotations

import numpy as np
import pytest

from mlb_nav_env import _agent_kernels as AK
from mlb_nav_env import _kernels as K
from mlb_nav_env import fleet
from mlb_nav_env.fleet import _kernels as FK


def forklift_on_a_line(x: float = 0.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A forklift at (x, 0) facing +x on a closed route (0, 0) -> (20, 0) -> (0, 0)."""
    pts = np.array([[0.0, 0.0], [20.0, 0.0], [0.0, 0.0]])
    a = np.zeros((1, AK.N_AGENT))
    a[0, [AK.A_X, AK.A_Y, AK.A_THETA]] = x, 0.0, 0.0
    a[0, AK.A_SHAPE] = AK.SHAPE_RECT
    a[0, AK.A_HALF_LENGTH], a[0, AK.A_HALF_WIDTH] = 0.9, 0.45
    a[0, AK.A_SPEED] = 1.0
    a[0, AK.A_SEG], a[0, AK.A_S] = 0, x
    a[0, AK.A_ROUTE_START], a[0, AK.A_ROUTE_END] = 0, 2
    a[0, AK.A_DIR] = 1
    return a, pts, np.zeros(3)


def robots_at(*xy) -> np.ndarray:
    st = np.zeros((len(xy), FK.N_FSTATE))
    st[:, [K.S_X, K.S_Y]] = np.array(xy, dtype=float)
    return st


def test_an_agent_stops_for_the_robot_in_its_lane_not_the_nearest():
    # robot 0 stands beside the forklift (the nearest, out of its lane), robot 1 in its
    # lane 1.6 m ahead of its centre: seeing the nearest robot only, the forklift drove
    # on into robot 1; now it stops
    beside, ahead = (5.3, -1.0), (6.6, 0.0)
    assert np.hypot(0.3, 1.0) < 1.6
    a, pts, pause = forklift_on_a_line(5.0)
    AK.move_agents(a, pts, pause, *beside, 0.3, 0.1)  # the nearest robot only
    assert a[0, AK.A_X] == pytest.approx(5.1)
    for robots in [(beside, ahead), (ahead, beside), (beside, ahead, (6.6, 0.5))]:
        a, pts, pause = forklift_on_a_line(5.0)
        FK._move_agents(a, pts, pause, robots_at(*robots), 0.3, 0.1)
        assert a[0, AK.A_X] == pytest.approx(5.0), robots  # stopped
        assert a[0, AK.A_BLOCKED] > 0.0
    # nobody in its lane: it drives on
    a, pts, pause = forklift_on_a_line(5.0)
    FK._move_agents(a, pts, pause, robots_at(beside, (9.0, 0.0)), 0.3, 0.1)
    assert a[0, AK.A_X] == pytest.approx(5.1)


def test_keep_out_follows_the_route_ahead_and_both_ways_when_stopped():
    a, pts, _ = forklift_on_a_line(5.0)
    out = np.zeros((6, 5))
    a[0, AK.A_V] = 1.0  # driving: only ahead, half-length + 1.5 m
    k = FK.agent_keepout(a, pts, 1.5, out)
    assert k == 1
    assert out[0].tolist() == pytest.approx([5.0, 0.0, 7.4, 0.0, np.hypot(0.9, 0.45)])
    a[0, AK.A_V] = 0.0  # standing still: it may turn back, so both ways
    k = FK.agent_keepout(a, pts, 1.5, out)
    assert k == 2
    assert out[1, :4].tolist() == pytest.approx([5.0, 0.0, 2.6, 0.0])
    # near the end of a leg the capsules follow the route round its corner
    a, pts, _ = forklift_on_a_line(19.0)
    a[0, AK.A_V] = 1.0
    k = FK.agent_keepout(a, pts, 1.5, out)
    assert k == 2 and out[0, 2:4].tolist() == pytest.approx([20.0, 0.0])
    assert out[1, :4].tolist() == pytest.approx([20.0, 0.0, 18.6, 0.0])


def test_mapf_fleet_among_people_and_forklifts():
    # N = 10 with 10 people and forklifts, seed 1000: a person stood at the end of its
    # route with a robot in its way back, the robot stopped for the person, both waited
    # for good and the robots queued behind (last benchmark: 115 deadlocks and 307
    # robot-person contacts in 20 episodes). Robots are now planned out of where the
    # agents drive next, give back released cells there when at rest, stop for agents
    # crossing their braking path, and agents stop for the robot in their lane.
    env = fleet.parallel_env(robots=10, coordination="mapf", dynamic_obstacles=10,
                             time_limit=150.0)
    from mlb_nav_env.fleet.episodes import run_fleet_episode

    e = run_fleet_episode(env, 1000)
    assert (e.robot_pairs, e.collisions_shelf, e.collisions_agent) == (0, 0, 0)
    assert e.deadlocks == 0
    assert e.tasks >= 8
    assert env.coordinator.stats["off_track_ticks"] == 0


def _first_touch(path: np.ndarray, s0: float, reach: float, r: float, agents) -> float:
    """Reference for the controller's check: arc length [m] past ``s0`` along ``path``
    where a disc of radius ``r`` first overlaps an agent standing still (an exact
    footprint; sampled every 5 mm), inf within ``reach``."""
    seg = np.diff(path, axis=0)
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(*seg.T))])
    for s in np.arange(s0 + 0.005, min(arc[-1], s0 + reach), 0.005):
        p = np.array([np.interp(s, arc, path[:, 0]), np.interp(s, arc, path[:, 1])])
        if any(AK.disc_overlaps_agent(p[0], p[1], r, a) for a in agents if a[AK.A_V] <= 0):
            return s - s0
    return np.inf


def test_a_robot_stops_where_its_path_meets_an_agent_standing_still_not_its_heading():
    # N = 10, 10 people, seed 1013: a robot stood 9 minutes beside a stopped forklift
    # (which, with the robot within reach of its corners, could not turn away): its
    # heading's corridor met the forklift's side, its path passed 0.1 m clear.
    a, _, _ = forklift_on_a_line(0.0)
    a[0, AK.A_X], a[0, AK.A_Y], a[0, AK.A_THETA] = 22.05, 15.95, np.pi / 2
    x, y = 21.18, 15.2
    beside = np.array([[21.2, 15.2], [21.2, 16.8], [18.0, 16.8]])  # 0.1 m clear
    args = (x, y, 0.3, 0.03, a)
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(beside, axis=0).T))])
    got = FK._still_block(beside, arc, 0, 3, 0, 0.02, 1.5, *args)
    assert got == np.inf and _first_touch(beside, 0.02, 1.5, 0.33, a) == np.inf
    # a path that turns into it (the robot within reach of its corners: exact)
    into = np.array([[21.2, 15.2], [20.4, 15.2], [20.4, 14.4], [22.0, 14.4]])
    a[0, AK.A_X], a[0, AK.A_Y], a[0, AK.A_THETA] = 22.2, 14.4, 0.0
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(into, axis=0).T))])
    got = FK._still_block(into, arc, 0, 4, 0, 0.0, 3.0, *args)
    ref = _first_touch(into, 0.0, 3.0, 0.33, a)
    assert 1.6 < ref < 3.0 and ref <= got <= ref + 0.05 + 1e-9  # one sample late at most
    # a driving agent is the lidar's: not checked here
    a[0, AK.A_V] = 1.0
    assert FK._still_block(into, arc, 0, 4, 0, 0.0, 3.0, *args) == np.inf


@pytest.mark.parametrize("seed", range(20))
def test_the_path_check_matches_a_sampled_reference(seed):
    rng = np.random.default_rng(seed)
    path = np.cumsum(rng.uniform(-1.5, 1.5, (5, 2)), axis=0)
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(path, axis=0).T))])
    agents = np.zeros((3, AK.N_AGENT))
    for a in agents:
        a[AK.A_X], a[AK.A_Y] = path[rng.integers(1, 5)] + rng.uniform(-1.0, 1.0, 2)
        a[AK.A_THETA] = rng.uniform(-np.pi, np.pi)
        a[AK.A_SHAPE] = rng.choice([AK.SHAPE_DISC, AK.SHAPE_RECT])
        a[AK.A_HALF_LENGTH] = 0.25 if a[AK.A_SHAPE] == AK.SHAPE_DISC else 0.9
        a[AK.A_HALF_WIDTH] = 0.25 if a[AK.A_SHAPE] == AK.SHAPE_DISC else 0.45
    x, y = path[0]
    for a in agents:  # never start inside one (the robot may drive away from those)
        if AK.disc_overlaps_agent(x, y, 0.35, a):
            a[AK.A_X] += 5.0
    # a robot within reach of a forklift's corners: its exact rectangle, else the
    # circle it may turn in (the reference takes the exact one: check only the former)
    near = np.hypot(agents[:, AK.A_X] - x, agents[:, AK.A_Y] - y) <= np.hypot(0.9, 0.45) + 0.32
    agents[(agents[:, AK.A_SHAPE] == AK.SHAPE_RECT) & ~near, AK.A_V] = 1.0
    got = FK._still_block(path, arc, 0, 5, 0, 0.0, 4.0, x, y, 0.3, 0.03, agents)
    ref = _first_touch(path, 0.0, 4.0, 0.33, agents)
    if np.isinf(ref):
        assert got == np.inf or got >= min(4.0, arc[-1]) - 0.05
    else:
        assert ref - 1e-9 <= got <= ref + 0.05 + 1e-9
