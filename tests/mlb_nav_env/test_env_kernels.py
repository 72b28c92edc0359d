"""The compiled world-model kernels against the slow references of nav_reference.py."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from nav_reference import (
    cast_ray,
    collides,
    lookahead_points,
    project,
    to_robot,
    unicycle,
)

from mlb_nav_env import EnvConfig
from mlb_nav_env import _kernels as K
from mlb_nav_env.agents import Agents
from mlb_nav_env.reference import polyline
from mlb_nav_env.scenes import clearance_field

_none = Agents.none()
NO_AGENTS = (_none.state, _none.route_points, _none.route_pauses)


def random_grid(rng, h=24, w=30, density=0.12):
    occ = rng.random((h, w)) < density
    return np.ascontiguousarray(occ, dtype=np.uint8)


@pytest.mark.parametrize("res,origin", [(0.1, (0.0, 0.0)), (0.05, (-1.3, 2.2))])
def test_collision_matches_reference(rng, res, origin):
    for trial in range(6):
        occ = random_grid(rng, density=0.05 * trial)
        clr = clearance_field(occ.astype(bool), res)
        h, w = occ.shape
        for _ in range(300):
            x = origin[0] + rng.uniform(-0.2, w * res + 0.2)
            y = origin[1] + rng.uniform(-0.2, h * res + 0.2)
            radius = rng.uniform(0.02, 0.6)
            got = K.collides(x, y, radius, occ, clr, res, *origin)
            assert got == collides(x, y, radius, occ, res, origin), (x, y, radius)


def test_clearance_counts_the_outside_as_blocked():
    clr = clearance_field(np.zeros((5, 7), bool), 0.1)
    assert clr[2, 3] == pytest.approx(0.3)  # three cells from the bottom and top edges
    assert clr[0, 0] == pytest.approx(0.1)


@pytest.mark.parametrize("res,origin", [(0.1, (0.0, 0.0)), (0.05, (0.7, -0.4))])
def test_ray_cast_matches_reference(rng, res, origin):
    for trial in range(5):
        occ = random_grid(rng, density=0.04 * trial)
        clr = clearance_field(occ.astype(bool), res)
        h, w = occ.shape
        for _ in range(300):
            x = origin[0] + rng.uniform(0, w * res)
            y = origin[1] + rng.uniform(0, h * res)
            a = rng.uniform(-math.pi, math.pi)
            if rng.random() < 0.1:  # axis-aligned rays
                a = rng.choice([0.0, math.pi / 2, math.pi, -math.pi / 2])
            dx, dy = math.cos(a), math.sin(a)
            rmax = rng.uniform(0.1, 3.0)
            got = K.cast_ray(x, y, dx, dy, rmax, occ, clr, res, *origin)
            want = cast_ray(x, y, dx, dy, rmax, occ, res, origin)
            assert got == pytest.approx(want, abs=1e-6), (x, y, a, rmax)


def test_ray_cast_long_open_floor_uses_clearance_leaps():
    occ = np.zeros((200, 400), np.uint8)
    occ[:, 399] = 1
    clr = clearance_field(occ.astype(bool), 0.05)
    got = K.cast_ray(0.025, 5.0, 1.0, 0.0, 50.0, occ, clr, 0.05, 0.0, 0.0)
    assert got == pytest.approx(399 * 0.05 - 0.025, abs=1e-6)


@given(st.integers(0, 2**32 - 1))
@settings(max_examples=60, deadline=None)
def test_projection_matches_global_nearest(seed):
    rng = np.random.default_rng(seed)
    # A path that never folds back: x increases, y wanders.
    n = int(rng.integers(2, 12))
    pts = np.cumsum(np.stack([rng.uniform(0.2, 1.5, n), rng.uniform(-1, 1, n)], 1), 0)
    points, arc = polyline(pts)
    seg = int(rng.integers(0, n - 1))
    # A point near segment seg.
    t = rng.uniform(0, 1)
    q = points[seg] + t * (points[seg + 1] - points[seg]) + rng.normal(0, 0.05, 2)
    _, s, cross = K.project(q[0], q[1], points, arc, seg, 1e9, 1e9)
    _, s_ref, cross_ref = project(q[0], q[1], points)
    assert s == pytest.approx(s_ref, abs=1e-9)
    assert cross == pytest.approx(cross_ref, abs=1e-9)


def test_projection_sign_is_positive_left_of_the_path():
    points, arc = polyline(np.array([[0.0, 0.0], [2.0, 0.0]]))
    assert K.project(1.0, 0.5, points, arc, 0, 1.0, 2.0)[2] == pytest.approx(0.5)
    assert K.project(1.0, -0.5, points, arc, 0, 1.0, 2.0)[2] == pytest.approx(-0.5)


def _world_arrays(cfg, occ, res, points, arc):
    from mlb_nav_env.world import World

    world = World(cfg)
    p = world.params.copy()
    p[K.P_RES] = res
    p[K.P_OX] = p[K.P_OY] = 0.0
    clr = clearance_field(occ.astype(bool), res)
    return world, p, clr


@given(st.integers(0, 2**32 - 1))
@settings(max_examples=40, deadline=None)
def test_step_integrates_the_unicycle_and_limits_acceleration(seed):
    rng = np.random.default_rng(seed)
    cfg = EnvConfig()
    occ = np.zeros((100, 100), np.uint8)
    points, arc = polyline(np.array([[1.0, 5.0], [9.0, 5.0]]))
    world, p, clr = _world_arrays(cfg, occ, 0.1, points, arc)
    v0, w0 = rng.uniform(0, cfg.max_speed), rng.uniform(-cfg.max_turn_rate, cfg.max_turn_rate)
    th0 = rng.uniform(-math.pi, math.pi)
    state = np.zeros(K.N_STATE)
    state[[K.S_X, K.S_Y, K.S_THETA, K.S_V, K.S_W]] = 5.0, 5.0, th0, v0, w0
    act = rng.uniform(-1.3, 1.3, 2)  # beyond [-1, 1] too: clipped
    obs = np.zeros(world.observation_layout.size, np.float32)
    ranges, terms = np.zeros(cfg.n_rays), np.zeros(K.N_TERMS)
    K.step(state, act, p, occ, clr, points, arc, world.rays, obs, ranges, terms, *NO_AGENTS)
    a = np.clip(act, -1, 1)
    v_cmd, w_cmd = (a[0] + 1) / 2 * cfg.max_speed, a[1] * cfg.max_turn_rate
    dv, dw = cfg.max_acceleration * cfg.dt, cfg.max_angular_acceleration * cfg.dt
    v = v0 + np.clip(v_cmd - v0, -dv, dv)
    w = w0 + np.clip(w_cmd - w0, -dw, dw)
    x, y, th = unicycle(5.0, 5.0, th0, v, w, cfg.dt)
    assert state[K.S_V] == pytest.approx(v) and state[K.S_W] == pytest.approx(w)
    assert state[K.S_X] == pytest.approx(x, abs=1e-5)
    assert state[K.S_Y] == pytest.approx(y, abs=1e-5)
    assert math.remainder(state[K.S_THETA] - th, 2 * math.pi) == pytest.approx(0, abs=1e-9)
    assert -math.pi < state[K.S_THETA] <= math.pi


@given(st.integers(0, 2**32 - 1))
@settings(max_examples=40, deadline=None)
def test_observation_matches_reference(seed):
    rng = np.random.default_rng(seed)
    cfg = EnvConfig(n_waypoints=int(rng.integers(1, 10)), n_rays=int(rng.integers(1, 12)),
                    waypoint_spacing=float(rng.uniform(0.2, 1.5)))
    res = 0.1
    occ = np.zeros((60, 80), np.uint8)
    occ[rng.integers(0, 60, 30), rng.integers(0, 80, 30)] = 1
    n = int(rng.integers(2, 8))
    pts = np.cumsum(np.stack([rng.uniform(0.3, 1.0, n), rng.uniform(-0.5, 0.5, n)], 1), 0)
    points, arc = polyline(pts + np.array([1.0, 3.0]))
    world, p, clr = _world_arrays(cfg, occ, res, points, arc)
    state = np.zeros(K.N_STATE)
    x, y = points[0] + rng.normal(0, 0.2, 2)
    th = rng.uniform(-math.pi, math.pi)
    state[[K.S_X, K.S_Y, K.S_THETA, K.S_V, K.S_W]] = x, y, th, 0.4, -0.3
    obs = np.zeros(world.observation_layout.size, np.float32)
    ranges = np.zeros(cfg.n_rays)
    K.start(state, p, occ, clr, points, arc, world.rays, obs, ranges, NO_AGENTS[0])
    lay = world.observation_layout
    _, s, cross = project(x, y, points)
    wp = lookahead_points(points, s, cfg.waypoint_spacing, cfg.n_waypoints)
    want_wp = to_robot(wp - [x, y], th, world.waypoint_scale)
    np.testing.assert_allclose(obs[lay.waypoints].reshape(-1, 2), want_wp, atol=1e-6)
    angles = th + world.ray_angles
    want_lidar = [cast_ray(x, y, math.cos(a), math.sin(a), cfg.lidar_range, occ, res)
                  for a in angles]
    np.testing.assert_allclose(ranges, want_lidar, atol=1e-6)
    np.testing.assert_allclose(obs[lay.lidar], np.array(want_lidar) / cfg.lidar_range, atol=1e-6)
    np.testing.assert_allclose(obs[lay.velocity], [0.4 / cfg.max_speed, -0.3 / cfg.max_turn_rate],
                               atol=1e-6)
    np.testing.assert_allclose(obs[lay.goal], to_robot(points[-1] - [x, y], th, cfg.goal_range)[0],
                               atol=1e-6)
    assert obs[lay.cross_track][0] == pytest.approx(
        np.clip(cross / cfg.cross_track_range, -1, 1), abs=1e-6)


def test_non_finite_action_changes_nothing():
    cfg = EnvConfig()
    occ = np.zeros((50, 50), np.uint8)
    points, arc = polyline(np.array([[1.0, 1.0], [4.0, 1.0]]))
    world, p, clr = _world_arrays(cfg, occ, 0.1, points, arc)
    state = np.zeros(K.N_STATE)
    state[K.S_X] = state[K.S_Y] = 1.0
    before = state.copy()
    obs = np.zeros(world.observation_layout.size, np.float32)
    for bad in ([np.nan, 0.0], [0.0, np.inf], [-np.inf, np.nan]):
        status = K.step(state, np.array(bad), p, occ, clr, points, arc, world.rays, obs,
                        np.zeros(cfg.n_rays), np.zeros(K.N_TERMS), *NO_AGENTS)
        assert status == K.BAD_ACTION
        np.testing.assert_array_equal(state, before)


def test_rays_along_grid_lines_from_grid_lines_are_exact_and_fast(rng):
    """Regression: a ray with a 1e-16 component from a point on a cell boundary once
    advanced by 1e-9 m a step. Directions come from cos/sin of multiples of pi/4, as the
    lidar makes them; points lie on grid lines (give or take a rounding)."""
    import time

    res = 0.1
    occ = random_grid(rng, h=40, w=60, density=0.03)
    clr = clearance_field(occ.astype(bool), res)
    K.cast_ray(1.0, 1.0, 1.0, 0.0, 4.0, occ, clr, res, 0.0, 0.0)  # compiled / loaded
    kernel_time = 0.0  # the old bug stalled up to 1 s a ray; 400 sound rays take ~1 ms
    for _ in range(400):
        x = int(rng.integers(1, 59)) * res + rng.choice([0.0, 4e-16, -4e-16, 0.05])
        y = int(rng.integers(1, 39)) * res + rng.choice([0.0, 4e-16, -4e-16, 0.05])
        a = float(rng.integers(0, 8)) * math.pi / 4
        dx, dy = math.cos(a), math.sin(a)
        t0 = time.perf_counter()
        got = K.cast_ray(x, y, dx, dy, 4.0, occ, clr, res, 0.0, 0.0)
        kernel_time += time.perf_counter() - t0
        # Grazing a corner or an edge is a hit for closed squares and a miss for open
        # ones: the kernel's answer lies between the two.
        low = cast_ray(x, y, dx, dy, 4.0, occ, res, grow=1e-9)
        high = cast_ray(x, y, dx, dy, 4.0, occ, res, grow=-1e-9)
        assert low - 1e-6 <= got <= high + 1e-6, (x, y, a, got, low, high)
    assert kernel_time < 2.0, f"400 rays took {kernel_time:.2f} s: a ray stalled"
    # Through a corner of two diagonal obstacles (closed squares): a hit.
    occ = np.zeros((10, 10), np.uint8)
    occ[4, 5] = occ[5, 4] = 1
    clr = clearance_field(occ.astype(bool), res)
    got = K.cast_ray(0.05, 0.05, math.cos(math.pi / 4), math.sin(math.pi / 4), 4.0, occ, clr,
                     res, 0.0, 0.0)
    assert got == pytest.approx(math.hypot(0.45, 0.45), abs=1e-9)
