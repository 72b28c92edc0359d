"""Action and observation spaces: shapes, bounds, the Dict option and the arguments K, N
and the lidar range."""

from __future__ import annotations

import math

import numpy as np
import pytest
from gymnasium import spaces

from mlb_nav_env import MLBWarehouseEnv, PurePursuit
from mlb_nav_env.observation import ObservationLayout


def test_action_space():
    env = MLBWarehouseEnv()
    assert env.action_space == spaces.Box(-1.0, 1.0, (2,), np.float32)


@pytest.mark.parametrize("k,n", [(8, 16), (1, 1), (12, 40)])
def test_flat_observation_shape_and_finite_bounds(k, n):
    env = MLBWarehouseEnv(n_waypoints=k, n_rays=n)
    space = env.observation_space
    assert isinstance(space, spaces.Box) and space.dtype == np.float32
    assert space.shape == (2 * k + n + 5,)
    assert np.all(np.isfinite(space.low)) and np.all(np.isfinite(space.high))
    assert np.all(space.low >= -1) and np.all(space.high <= 1)
    obs, _ = env.reset(seed=0)
    assert obs.shape == space.shape and obs.dtype == np.float32


def test_observations_stay_in_the_space_while_driving():
    env = MLBWarehouseEnv(n_rays=24)
    policy = PurePursuit.for_env(env)
    rng = np.random.default_rng(0)
    for seed in range(6):
        obs, _ = env.reset(seed=seed)
        for _ in range(400):
            assert obs in env.observation_space
            action = policy(obs) if seed % 2 else rng.uniform(-1, 1, 2).astype(np.float32)
            obs, _, terminated, _, _ = env.step(action)
            if terminated:
                break


def test_dict_observation_matches_the_flat_one():
    flat, dct = MLBWarehouseEnv(), MLBWarehouseEnv(observation="dict")
    assert isinstance(dct.observation_space, spaces.Dict)
    assert set(dct.observation_space) == {"waypoints", "lidar", "velocity", "goal", "cross_track"}
    lay = ObservationLayout.of(flat.config)
    o_flat, _ = flat.reset(seed=2)
    o_dict, _ = dct.reset(seed=2)
    for _ in range(20):
        assert o_dict in dct.observation_space
        for name, part in o_dict.items():
            np.testing.assert_array_equal(part, o_flat[getattr(lay, name)])
        a = np.array([0.5, 0.1], np.float32)
        o_flat, *_ = flat.step(a)
        o_dict, *_ = dct.step(a)


def test_lidar_range_and_field_of_view_are_arguments():
    env = MLBWarehouseEnv(lidar_range=1.5, n_rays=9, lidar_fov=math.pi)
    env.reset(seed=0)
    assert env.world.ranges.max() <= 1.5
    angles = env.world.ray_angles
    assert angles[0] == pytest.approx(-math.pi / 2) and angles[-1] == pytest.approx(math.pi / 2)
    full = MLBWarehouseEnv(n_rays=4)
    np.testing.assert_allclose(full.world.ray_angles, [0, math.pi / 2, math.pi, -math.pi / 2],
                               atol=1e-12)


def test_waypoints_follow_the_reference_path():
    env = MLBWarehouseEnv(n_waypoints=5, waypoint_spacing=0.4)
    obs, _ = env.reset(seed=3, options=None)
    x, y, th = env.world.pose
    pts = obs[:10].reshape(5, 2).astype(np.float64) * env.world.waypoint_scale
    c, s = math.cos(th), math.sin(th)
    world = np.stack([x + c * pts[:, 0] - s * pts[:, 1], y + s * pts[:, 0] + c * pts[:, 1]], 1)
    path = env.reference_path
    arc = np.interp(np.arange(1, 6) * 0.4, path.arc, path.arc)
    want = np.stack([np.interp(arc, path.arc, path.points[:, 0]),
                     np.interp(arc, path.arc, path.points[:, 1])], 1)
    np.testing.assert_allclose(world, want, atol=1e-5)


def test_flatten_observation_of_the_dict_gives_the_flat_observation_in_order():
    """FlattenObservation on observation="dict" is the flat Box, value for value (the keys
    keep the flat order), so a policy trained on the flat env takes it (issue 17)."""
    import gymnasium as gym
    from gymnasium.wrappers import FlattenObservation

    flat = gym.make("MLBWarehouse-v0", layout="open")
    wrapped = FlattenObservation(gym.make("MLBWarehouse-v0", layout="open", observation="dict"))
    assert list(wrapped.env.observation_space.spaces) == [
        "waypoints", "lidar", "velocity", "goal", "cross_track"]
    assert wrapped.observation_space == flat.observation_space
    a, _ = flat.reset(seed=3)
    b, _ = wrapped.reset(seed=3)
    np.testing.assert_array_equal(a, b)
    for _ in range(5):
        action = flat.action_space.sample()
        a, *_ = flat.step(action)
        b, *_ = wrapped.step(action)
        np.testing.assert_array_equal(a, b)


def test_the_plain_ids_pickle_through_gym_make():
    """pickle.dumps(gym.make("MLBWarehouse-v0")) (Ray, AsyncVectorEnv) and the copy steps
    like the original."""
    import pickle

    import gymnasium as gym

    env = gym.make("MLBWarehouse-v0")
    copy = pickle.loads(pickle.dumps(env))
    a, _ = env.reset(seed=5)
    b, _ = copy.reset(seed=5)
    np.testing.assert_array_equal(a, b)
    assert copy.spec.id == "MLBWarehouse-v0"
