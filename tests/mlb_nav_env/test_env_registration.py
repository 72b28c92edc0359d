"""Registration: the id, the entry-point string, the time limit and the spec."""

from __future__ import annotations

import pickle
import subprocess
import sys
import textwrap

import gymnasium as gym

import mlb_nav_env
from mlb_nav_env import MLBWarehouseEnv


def test_registered_with_entry_point_string_and_time_limit():
    spec = gym.spec("MLBWarehouse-v0")
    assert spec.entry_point == "mlb_nav_env.env:MLBWarehouseEnv"
    assert isinstance(spec.entry_point, str)
    assert spec.max_episode_steps == mlb_nav_env.MAX_EPISODE_STEPS == 2000


def test_make_after_import(make_env):
    env = make_env()
    assert isinstance(env.unwrapped, MLBWarehouseEnv)
    assert isinstance(env, gym.wrappers.TimeLimit)
    obs, info = env.reset(seed=0)
    assert obs in env.observation_space
    assert info["planner"] == "mlb_astar"


def test_module_qualified_id_works_without_importing_the_package():
    code = textwrap.dedent("""
        import sys
        import gymnasium as gym
        assert "mlb_nav_env" not in sys.modules
        env = gym.make("mlb_nav_env:MLBWarehouse-v0", layout="open")
        obs, info = env.reset(seed=0)
        print(type(env.unwrapped).__name__, obs.shape[0], env.spec.max_episode_steps)
    """)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["MLBWarehouseEnv", "37", "2000"]


def test_spec_pickles_and_remakes(make_env):
    env = make_env(layout="open", n_rays=8, render_mode="rgb_array")
    spec = pickle.loads(pickle.dumps(env.spec))
    assert spec == env.spec
    again = gym.make(spec)
    try:
        assert again.unwrapped.config.n_rays == 8
        assert again.unwrapped.render_mode == "rgb_array"
        obs1, _ = env.reset(seed=4)
        obs2, _ = again.reset(seed=4)
        assert (obs1 == obs2).all()
    finally:
        again.close()


def test_importing_the_package_does_not_import_pygame():
    code = "import sys, mlb_nav_env, gymnasium as gym; gym.make('MLBWarehouse-v0').reset(seed=0);" \
           "print('pygame' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "False"
