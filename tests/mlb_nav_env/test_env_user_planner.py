"""A user's planner, registered by name, drives the env: static and dynamic episodes plan
with it and equal those of the built-in planner it wraps (Dijkstra) seed by seed."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import mlb_nav_env


def _episode(planner: str, seed: int, **kwargs):
    env = gym.make(mlb_nav_env.ENV_ID, planner=planner, layout="open", **kwargs)
    policy = mlb_nav_env.PurePursuit.for_env(env)
    obs, info = env.reset(seed=seed)
    planned = [info["planner"]]
    trace = [obs]
    rewards = []
    for _ in range(300):
        obs, reward, term, trunc, info = env.step(policy(obs))
        trace.append(obs)
        rewards.append(reward)
        planned.append(info["planner"])
        if term or trunc:
            break
    env.close()
    return sorted(set(planned)), np.array(trace), rewards


@pytest.mark.parametrize("kwargs", [{}, {"dynamic_obstacles": 3, "pallets": 2,
                                         "map_knowledge": "static_only", "replanning": True}])
def test_user_planner_by_name_in_the_env(toy_planner, kwargs):
    _, calls = toy_planner
    planned, trace, rewards = _episode("toy", 3, **kwargs)
    assert planned == ["toy"] and calls
    ref_planned, ref_trace, ref_rewards = _episode("dijkstra", 3, **kwargs)
    assert ref_planned == ["dijkstra"]
    np.testing.assert_array_equal(trace, ref_trace)
    assert rewards == ref_rewards


def test_unknown_planner_in_the_env():
    with pytest.raises(ValueError, match="unknown planner 'toy'"):
        gym.make(mlb_nav_env.ENV_ID, planner="toy")
