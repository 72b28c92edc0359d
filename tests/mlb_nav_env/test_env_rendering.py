"""Rendering: rgb_array frames, the human window (headless), the cached background, and
pygame confined to one module."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

import mlb_nav_env
from mlb_nav_env import MLBWarehouseEnv, PurePursuit
from mlb_nav_env.rendering import COLOURS
from planners.pictures import PALETTE, costmap_rgb


def drive(env, steps):
    policy = PurePursuit.for_env(env)
    obs = env.world.obs.copy()
    for _ in range(steps):
        obs, _, terminated, _, _ = env.step(policy(obs))
        if terminated:
            break


def colour_count(frame, name):
    colour = COLOURS[name] if name in COLOURS else getattr(PALETTE, name)
    return int(np.all(frame == colour, axis=-1).sum())


def test_rgb_array_frame_shows_the_scene():
    env = MLBWarehouseEnv(render_mode="rgb_array", layout="thesis")
    env.reset(seed=0, options={"query": "long"})
    drive(env, 30)
    frame = env.render()
    assert frame.shape == (600, 1000, 3) and frame.dtype == np.uint8
    assert frame.flags.c_contiguous and frame.flags.writeable
    for name in ("large_shelf", "small_shelf", "object_area", "inscribed", "free", "path",
                 "robot", "goal", "lidar", "lookahead"):
        assert colour_count(frame, name) > 0, name
    # The robot is drawn where it is: x right, y up, 20 px/m on the 50 m x 30 m floor.
    # (A point of the disc behind the centre: the heading line runs forward from it.)
    x, y, th = env.world.pose
    bx, by = x - 0.15 * np.cos(th), y - 0.15 * np.sin(th)
    assert tuple(frame[round(600 - by * 20), round(bx * 20)]) == COLOURS["robot"]


def test_frames_follow_the_robot_and_are_new_arrays():
    env = MLBWarehouseEnv(render_mode="rgb_array")
    env.reset(seed=1)
    a = env.render()
    drive(env, 10)
    b = env.render()
    assert not np.array_equal(a, b) and not np.shares_memory(a, b)


def test_background_is_drawn_once_per_scene():
    env = MLBWarehouseEnv(render_mode="rgb_array", layout="thesis")
    for seed in range(4):
        env.reset(seed=seed)
        env.render()
    renderer = env._renderer
    assert len(renderer._scene_layers) == 1
    pool = MLBWarehouseEnv(render_mode="rgb_array", layout_pool_size=2)
    for seed in range(10):
        pool.reset(seed=seed)
        pool.render()
    assert len(pool._renderer._scene_layers) == 2


@pytest.mark.parametrize("size", [(700, 480), (300, 500)])  # "open" is 20 m x 15 m
def test_render_size_letterboxes_the_map(size):
    env = MLBWarehouseEnv(render_mode="rgb_array", render_size=size, layout="open")
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (size[1], size[0], 3)
    assert colour_count(frame, "letterbox") > 0


def test_human_mode_headless_and_close_twice():
    env = MLBWarehouseEnv(render_mode="human", layout="open", dt=0.02)
    assert env.metadata["render_fps"] == pytest.approx(50.0)
    env.reset(seed=0)
    for _ in range(3):
        env.step(np.array([0.2, 0.0], np.float32))
    assert env.render() is None
    env.close()
    env.close()


def test_close_is_safe_twice_in_every_mode():
    for mode in (None, "rgb_array"):
        env = MLBWarehouseEnv(render_mode=mode)
        env.reset(seed=0)
        if mode:
            env.render()
        env.close()
        env.close()


def test_costmap_colours():
    costs = np.array([[0, 1, 120, 252, 253, 254, 255]], np.uint8)
    rgb = costmap_rgb(costs)
    assert tuple(rgb[0, 0]) == PALETTE.free and tuple(rgb[0, 1]) == PALETTE.band_far
    assert tuple(rgb[0, 3]) == PALETTE.band_near and tuple(rgb[0, 4]) == PALETTE.inscribed
    assert tuple(rgb[0, 5]) == PALETTE.lethal and tuple(rgb[0, 6]) == PALETTE.unknown
    two_rows = costmap_rgb(np.array([[0], [254]], np.uint8))
    assert tuple(two_rows[0, 0]) == PALETTE.lethal  # north up: the last row comes first


def test_only_the_rendering_package_imports_pygame():
    pkg = Path(mlb_nav_env.__file__).parent
    importers = sorted(p.relative_to(pkg).as_posix() for p in pkg.rglob("*.py")
                       if re.search(r"^\s*(import|from)\s+pygame", p.read_text(), re.M))
    assert importers == ["rendering/_pygame.py"]
