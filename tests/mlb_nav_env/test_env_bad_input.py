"""Bad input is answered clearly."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.error import ResetNeeded

from mlb_nav_env import EnvConfig, MLBWarehouseEnv


@pytest.mark.parametrize("bad", [[np.nan, 0.0], [0.0, np.inf], [-np.inf, np.nan]])
def test_non_finite_actions_raise(make_env, bad):
    env = make_env()
    env.reset(seed=0)
    env.step(np.zeros(2, np.float32))  # past the passive checker's first step
    with pytest.raises(ValueError, match="finite"):
        env.step(np.array(bad, np.float32))


@pytest.mark.parametrize("bad", [0.5, [0.1, 0.2, 0.3], np.zeros((2, 1)), "go"])
def test_wrong_shape_actions_raise(bad):
    env = MLBWarehouseEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"shape|could not convert"):
        env.step(bad)


def test_out_of_range_actions_are_clipped():
    a, b = MLBWarehouseEnv(), MLBWarehouseEnv()
    a.reset(seed=5)
    b.reset(seed=5)
    for big in ([3.0, -7.0], [-2.0, 1.5], [1e9, -1e9]):
        oa, ra, *_ = a.step(np.array(big, np.float32))
        ob, rb, *_ = b.step(np.clip(np.array(big, np.float32), -1, 1))
        np.testing.assert_array_equal(oa, ob)
        assert ra == rb


def test_lists_and_float64_actions_are_accepted():
    a, b = MLBWarehouseEnv(), MLBWarehouseEnv()
    a.reset(seed=1)
    b.reset(seed=1)
    np.testing.assert_array_equal(a.step([0.3, -0.2])[0],
                                  b.step(np.array([0.3, -0.2], np.float64))[0])


def test_step_before_reset():
    with pytest.raises(ResetNeeded, match="reset"):
        MLBWarehouseEnv().step(np.zeros(2, np.float32))


def test_step_after_termination():
    env = MLBWarehouseEnv(layout="open")
    env.reset(seed=0, options={"heading": 0.0})
    terminated = False
    for _ in range(2000):
        _, _, terminated, _, _ = env.step(np.array([1.0, 0.0], np.float32))
        if terminated:
            break
    assert terminated
    with pytest.raises(ResetNeeded, match="terminated"):
        env.step(np.zeros(2, np.float32))


def test_unknown_layout_name():
    with pytest.raises(ValueError, match=r"unknown layout 'warehouse9'.*thesis"):
        gym.make("MLBWarehouse-v0", layout="warehouse9")


def test_unknown_planner_name():
    with pytest.raises(ValueError, match=r"unknown planner 'rrt'.*mlb_astar"):
        gym.make("MLBWarehouse-v0", planner="rrt")


def test_unknown_argument():
    with pytest.raises(TypeError, match=r"unknown argument.*robot_size"):
        MLBWarehouseEnv(robot_size=0.3)


def test_missing_map_file(tmp_path):
    with pytest.raises(FileNotFoundError, match="does not exist"):
        MLBWarehouseEnv(layout=str(tmp_path / "nope.yaml"))


@pytest.mark.parametrize("field,value,match", [
    ("robot_radius", -0.3, "robot_radius must be > 0"),
    ("robot_radius", float("nan"), "robot_radius must be finite"),
    ("max_speed", 0, "max_speed must be > 0"),
    ("n_rays", 0, "n_rays must be >= 1"),
    ("n_waypoints", 2.5, "n_waypoints must be an int"),
    ("lidar_fov", 7.0, "lidar_fov must be <= 2 pi"),
    ("observation", "image", "observation must be 'flat' or 'dict'"),
    ("layout_pool_size", 0, "layout_pool_size must be >= 1"),
    ("render_size", (10, 10), "render_size"),
    ("layout", 42, "layout must be"),
    ("time_penalty", -1.0, "time_penalty must be >= 0"),
    ("robot_radius", 0.04, "below the grid resolution"),
])
def test_bad_config_values(field, value, match):
    with pytest.raises(ValueError, match=match):
        MLBWarehouseEnv(**{field: value})


def test_bad_render_mode():
    with pytest.raises(ValueError, match="render_mode"):
        MLBWarehouseEnv(render_mode="ansi")


def test_bad_config_object():
    with pytest.raises(TypeError, match="EnvConfig"):
        MLBWarehouseEnv(config={"n_rays": 4})


@pytest.mark.parametrize("options,match", [
    ({"teleport": True}, "unknown reset option"),
    ({"start": (1.0, 1.0)}, "go together"),
    ({"start": (1.0, np.nan), "goal": (2.0, 2.0)}, "finite"),
    ({"query": "long", "start": (1, 1), "goal": (2, 2)}, "either"),
    ({"query": "longest"}, "no query 'longest'"),
    ({"heading": "north"}, "heading"),
    ({"layout_index": 99}, "layout_index"),
    ({"start": (-5.0, 1.0), "goal": (10.0, 10.0)}, "outside"),
])
def test_bad_reset_options(options, match):
    env = MLBWarehouseEnv(layout="thesis")
    with pytest.raises(ValueError, match=match):
        env.reset(seed=0, options=options)


def test_start_on_an_obstacle_is_refused():
    env = MLBWarehouseEnv(layout="thesis")
    shelf = env.scenes.scene(0).shelves[0]
    with pytest.raises(ValueError, match="impassable"):
        env.reset(seed=0, options={"start": shelf.center, "goal": (25.0, 15.0)})


def test_render_without_mode_warns():
    env = MLBWarehouseEnv()
    env.reset(seed=0)
    with pytest.warns(UserWarning, match="render_mode|render mode"):
        assert env.render() is None


def test_config_from_kwargs_keeps_defaults():
    cfg = EnvConfig.from_kwargs(EnvConfig(n_rays=8), lidar_range=6.0)
    assert (cfg.n_rays, cfg.lidar_range, cfg.max_speed) == (8, 6.0, EnvConfig().max_speed)
