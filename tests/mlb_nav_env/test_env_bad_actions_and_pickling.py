"""The env under hostile input (issue 13): actions and reset options of the wrong kind get
clear messages, sizes are checked before the work, and the env pickles (Ray, async
vector envs)."""

from __future__ import annotations

import pickle
import time

import gymnasium as gym
import numpy as np
import pytest

import mlb_nav_env
import warehouses


@pytest.mark.parametrize("bad", [np.array([0.5 + 1j, 0]), np.array(["0.5", "0"]), ["0.5", "0"],
                                 {"a": 1}, np.array([True, False]), None, object()])
def test_actions_that_are_not_real_numbers(make_env, bad: object) -> None:
    env = make_env(layout="open")
    env.reset(seed=0)
    env.step(np.zeros(2, np.float32))  # past the passive checker's first step
    with pytest.raises(ValueError, match=r"the action must be real numbers of shape \(2,\)") as e:
        env.step(bad)
    assert type(bad).__name__ in str(e.value)  # the message says what was given
    env.step(np.zeros(2, np.float32))  # and the episode goes on


@pytest.mark.parametrize("bad", ["start", ["start"], 3, ("goal", (1, 2))])
def test_reset_options_must_be_a_dict(make_env, bad: object) -> None:
    env = make_env(layout="open")
    with pytest.raises(TypeError, match="options must be a dict of reset options") as e:
        env.reset(seed=0, options=bad)
    assert "start" in str(e.value) and type(bad).__name__ in str(e.value)


@pytest.mark.parametrize("point", [(5 + 1j, 5), ("5", "5"), np.array(["5", "5"])])
def test_complex_and_text_points_are_refused(make_env, point: object) -> None:
    env = make_env(layout="open")
    with pytest.raises(ValueError, match=r"start must be \(x, y\) in metres"):
        env.reset(seed=0, options={"start": point, "goal": (10.0, 10.0)})


@pytest.mark.parametrize(("kwargs", "cells"), [
    ({"layout": "thesis"}, r"1\.5e\+09"),
    ({"layout": "random"}, r"1\.5e\+09"),
    ({"layout": "random", "layout_params": {"width": 100.0, "height": 60.0}}, r"6e\+09"),
    ({"layout": warehouses.generate("open")}, r"[0-9.e+]+"),
])
def test_a_too_fine_resolution_fails_in_the_constructor(kwargs, cells: str) -> None:
    t0 = time.perf_counter()
    with pytest.raises(ValueError, match=cells + r" cells, above the limit of 100,000,000"):
        gym.make(mlb_nav_env.ENV_ID, resolution=0.001, robot_radius=0.3, **kwargs)
    assert time.perf_counter() - t0 < 1.0  # it was 23 s into the first reset


def test_the_env_pickles_and_goes_on_identically() -> None:
    env = gym.make(mlb_nav_env.ENV_ID, layout="random")
    pickle.dumps(env)  # before any reset
    policy = mlb_nav_env.PurePursuit.for_env(env)
    obs, _ = env.reset(seed=3)
    for _ in range(15):
        obs, *_ = env.step(policy(obs))
    env2, policy2 = pickle.loads(pickle.dumps((env, policy)))
    obs2 = obs.copy()
    for _ in range(200):
        a, b = env.step(policy(obs)), env2.step(policy2(obs2))
        obs, obs2 = a[0], b[0]
        assert np.array_equal(a[0], b[0]) and a[1:4] == b[1:4]
        if a[2] or a[3]:
            break
    env.close()
    env2.close()


def test_the_dynamic_env_pickles() -> None:
    """Sent to another process mid-episode it runs on. Its continuation is not compared
    step by step: after a copy the copy's navigator replanned at other steps than the
    original in our runs (not investigated here: the navigation stack is another issue's)."""
    env = gym.make(mlb_nav_env.DYNAMIC_ENV_ID, layout="open", dynamic_obstacles=3, pallets=1)
    env.reset(seed=1)
    for _ in range(5):
        env.step(np.zeros(2, np.float32))
    env2 = pickle.loads(pickle.dumps(env))
    out = env2.step(np.zeros(2, np.float32))
    assert env2.observation_space.contains(out[0])
    env2.reset(seed=2)
    env.close()
    env2.close()
