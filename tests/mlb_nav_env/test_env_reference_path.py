"""The reference path is collision-free for the robot's disc, over many seeds: the
planner's costmap marks cells within robot_radius + path_margin of an obstacle impassable."""

from __future__ import annotations

import numpy as np
import pytest
from numba import njit

from mlb_nav_env import MLBWarehouseEnv
from mlb_nav_env import _kernels as K


@njit(cache=True)
def collides_along(points, radius, occ, clearance, res, ox, oy, step):  # pragma: no cover
    """Does the disc collide anywhere along the polyline, sampled every ``step`` metres?
    (The collision kernel is checked against the brute-force reference in
    test_env_kernels.)"""
    for i in range(points.shape[0] - 1):
        ax, ay = points[i, 0], points[i, 1]
        ex, ey = points[i + 1, 0] - ax, points[i + 1, 1] - ay
        n = max(2, int(np.hypot(ex, ey) / step) + 2)
        for j in range(n):
            t = j / (n - 1)
            if K.collides(ax + t * ex, ay + t * ey, radius, occ, clearance, res, ox, oy):
                return True
    return False


CASES = [
    ({}, 400),  # random layouts, the default pool
    ({"layout_seed": 1, "layout_pool_size": 16}, 200),
    ({"layout": "thesis"}, 100),
    ({"layout": "open"}, 50),
    ({"layout": "corridors"}, 100),
    ({"layout": "thesis", "resolution": 0.05}, 60),
    ({"smoothing_threshold": 252.0}, 200),  # the most aggressive smoothing
    ({"robot_radius": 0.45}, 100),
]


@pytest.mark.parametrize("kwargs,n_seeds", CASES, ids=[str(c[0]) for c in CASES])
def test_reference_path_is_collision_free_for_the_disc(kwargs, n_seeds):
    env = MLBWarehouseEnv(**kwargs)
    radius = env.config.robot_radius
    for seed in range(n_seeds):
        env.reset(seed=seed)
        s = env.scene
        hit = collides_along(env.reference_path.points, radius, s.occupancy, s.clearance,
                             s.resolution, s.origin[0], s.origin[1], 0.01)
        assert not hit, f"seed {seed}: the reference path of {s.name} collides"


def test_inscribed_band_is_the_robot_radius_plus_the_margin():
    env = MLBWarehouseEnv(layout="thesis")
    scene = env.scenes.scene(0)
    cm = scene.costmap
    inscribed = cm.costs == 253
    free = ~scene.occupancy.astype(bool)
    # Every free cell whose centre is within robot_radius + margin of an obstacle centre
    # is 253, and no cell beyond that is.
    near = free & (scene.clearance <= env.config.inscribed_radius + 1e-9)
    np.testing.assert_array_equal(inscribed, near)
    assert env.config.inscribed_radius == pytest.approx(0.3 + 2 * 0.1)
