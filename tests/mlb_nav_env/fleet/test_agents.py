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
