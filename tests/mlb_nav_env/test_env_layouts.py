"""The layout argument (names, objects, costmaps, ROS maps), the scene cache and the
reset options."""

from __future__ import annotations

import numpy as np
import pytest

import planners
import warehouses
from mlb_nav_env import MLBWarehouseEnv
from mlb_nav_env.scenes import SceneSource


@pytest.mark.parametrize("name", ["thesis", "open", "corridors", "random"])
def test_named_layouts(name):
    env = MLBWarehouseEnv(layout=name)
    obs, info = env.reset(seed=0)
    assert info["layout"].startswith(name)
    assert obs in env.observation_space
    w, h = env.scene.size_m
    assert 0 < info["start"][0] < w and 0 < info["goal"][1] < h


def test_random_pool_is_seeded_and_shared_by_envs_of_a_process():
    a = MLBWarehouseEnv(layout_pool_size=3, layout_seed=11)
    b = MLBWarehouseEnv(layout_pool_size=3, layout_seed=11)
    c = MLBWarehouseEnv(layout_pool_size=3, layout_seed=12)
    assert len(a.scenes) == 3
    for i in range(3):
        assert a.scenes.scene(i) is b.scenes.scene(i)  # one cached costmap per layout
    assert not np.array_equal(a.scenes.scene(0).occupancy, c.scenes.scene(0).occupancy)
    names = {a.reset(seed=s)[1]["layout"] for s in range(30)}
    assert names == {"random#0", "random#1", "random#2"}


def test_cached_layout_resets_do_no_preprocessing():
    env = MLBWarehouseEnv(layout="thesis")
    env.preload()
    for seed in range(5):
        _, info = env.reset(seed=seed)
        assert info["preprocessing_time"] == 0.0  # graph and landmark tables were cached
    assert env.scene is env.scenes.scene(0)


def test_layout_object():
    layout = warehouses.generate("random", seed=99)
    env = MLBWarehouseEnv(layout=layout)
    _, info = env.reset(seed=0)
    assert env.scene.layout is layout and info["layout"] == "layout"
    assert env.scene.shelves == layout.shelves


def test_costmap_object():
    occ = np.zeros((60, 100), bool)
    occ[[0, -1], :] = occ[:, [0, -1]] = True
    occ[25:60, 50] = True  # a wall from the top, open below
    cm = planners.Costmap.from_occupancy(occ, resolution=0.1,
                                         inflation=planners.ThesisInflation(6, 0.5))
    env = MLBWarehouseEnv(layout=cm)
    _, info = env.reset(seed=0, options={"start": (2.05, 3.05), "goal": (8.05, 3.05)})
    assert env.scene.costmap is cm
    assert info["path_length"] > 6.0  # around the wall


def test_ros_map_yaml(shared_data):
    path = shared_data / "ros_maps" / "turtlebot3_world.yaml"
    env = MLBWarehouseEnv(layout=str(path), robot_radius=0.1, min_goal_distance=1.0,
                          inflation_radius=0.2)
    obs, info = env.reset(seed=0)
    assert info["layout"] == "turtlebot3_world.yaml"
    assert env.scene.resolution == pytest.approx(0.05)
    assert obs in env.observation_space
    # The bands follow the map's own 0.05 m grid: inscribed = 0.1 m + two 0.05 m cells.
    scene = env.scene
    free = scene.occupancy == 0
    near = free & (scene.clearance <= 0.2 + 1e-9)
    assert near.any() and (scene.costmap.costs[near] == 253).all()
    assert (scene.costmap.costs[free & ~near] < 253).all()


def test_saved_ros_map_round_trip(tmp_path):
    layout = warehouses.generate("open")
    yaml_path = tmp_path / "open.yaml"
    warehouses.save_map(layout.to_occupancy(0.1), yaml_path, resolution=0.1)
    env = MLBWarehouseEnv(layout=yaml_path)
    _, info = env.reset(seed=1)
    assert info["path_length"] > 0


def test_query_and_layout_index_options():
    env = MLBWarehouseEnv(layout="thesis")
    queries = env.scenes.scene(0).queries
    for name, (start, goal) in queries.items():
        _, info = env.reset(seed=0, options={"query": name, "heading": 0.5})
        assert info["start"] == pytest.approx(start) and info["goal"] == pytest.approx(goal)
        assert env.world.pose[2] == pytest.approx(0.5)
    pool = MLBWarehouseEnv(layout_pool_size=4)
    _, info = pool.reset(seed=0, options={"layout_index": 2})
    assert info["layout"] == "random#2"


def test_scene_grids():
    src = SceneSource(MLBWarehouseEnv(layout="thesis").config)
    scene = src.scene(0)
    assert scene.occupancy.dtype == np.uint8 and scene.occupancy.shape == scene.costmap.shape
    assert (scene.occupancy == (scene.costmap.costs >= 254)).all()
    assert scene.clearance.min() == 0.0 and not scene.clearance.flags.writeable
    kinds = {s.kind.name for s in scene.shelves}
    assert kinds == {"LARGE_SHELF", "SMALL_SHELF", "OBJECT_AREA"}
