"""The episode set-up on the world side is a pure function of (config, scene, rng): the
same generator state gives the same trip, pallets and agents, and the env's reset is
exactly these functions fed with its ``np_random``."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import mlb_nav_env
from mlb_nav_env import EnvConfig
from mlb_nav_env.scenes import SceneSource
from mlb_nav_env.trips import dynamic_setup, sample_trip

CFG = EnvConfig(layout="thesis", dynamic_obstacles=6, pallets=4, map_knowledge="static_only",
                replanning=True)


def _setup(seed: int):
    scene = SceneSource(CFG).scene(0)
    rng = np.random.default_rng(seed)
    trip = sample_trip(CFG, scene, rng, {}, CFG.planner)
    return trip, dynamic_setup(CFG, scene, rng, trip), rng.random()


def test_same_rng_same_setup():
    (ta, a, ra), (tb, b, rb) = _setup(5), _setup(5)
    np.testing.assert_array_equal(ta.start, tb.start)
    np.testing.assert_array_equal(ta.path.points, tb.path.points)
    assert a.pallets == b.pallets and len(a.pallets) > 0
    np.testing.assert_array_equal(a.agents.state, b.agents.state)
    np.testing.assert_array_equal(a.grids[0], b.grids[0])
    assert a.tables is b.tables  # the floor's cached default tables
    assert ra == rb  # the generator advanced by the same draws
    assert _setup(6)[1].pallets != a.pallets


def test_env_reset_is_the_setup():
    env = gym.make(mlb_nav_env.ENV_ID, config=CFG)
    env.reset(seed=11)
    rng, _ = gym.utils.seeding.np_random(11)  # what reset(seed=11) seeds np_random with
    scene = env.unwrapped.scenes.pick(rng)
    trip = sample_trip(CFG, scene, rng, {}, CFG.planner)
    setup = dynamic_setup(CFG, scene, rng, trip)
    world = env.unwrapped.world
    assert world.pallets == setup.pallets
    np.testing.assert_array_equal(world.agents.state[:, :3], setup.agents.state[:, :3])
    env.close()


def test_bad_options():
    scene = SceneSource(CFG).scene(0)
    rng = np.random.default_rng(0)
    with pytest.raises(ValueError, match="go together"):
        sample_trip(CFG, scene, rng, {"start": (1.0, 1.0)}, CFG.planner)
    with pytest.raises(ValueError, match="no query 'nope'"):
        sample_trip(CFG, scene, rng, {"query": "nope"}, CFG.planner)
