"""The scripted controller shipped with the package reaches the goal without collision in
at least 98 % of 200 seeded episodes on random layouts."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import mlb_nav_env
from mlb_nav_env import PurePursuit
from mlb_nav_env.episodes import evaluate, rollout


def test_pure_pursuit_success_rate_on_random_layouts():
    env = gym.make(mlb_nav_env.ENV_ID)  # defaults: random layouts, MLB A*, 0.3 m robot
    result = evaluate(env, PurePursuit.for_env(env), seeds=range(200))
    env.close()
    failures = [(e.seed, e.layout, e.steps, e.collision) for e in result.failures()]
    successes_without_collision = sum(e.success and not e.collision for e in result.episodes)
    assert successes_without_collision / 200 >= 0.98, failures
    assert len({e.layout for e in result.episodes}) == 8  # the whole pool was visited


@pytest.mark.parametrize("layout", ["thesis", "corridors", "open"])
def test_pure_pursuit_on_the_thesis_environments(layout):
    env = gym.make(mlb_nav_env.ENV_ID, layout=layout)
    result = evaluate(env, PurePursuit.for_env(env), seeds=range(30))
    env.close()
    assert result.success_rate >= 0.98 and result.collision_rate == 0.0


def test_pure_pursuit_drives_the_thesis_queries():
    env = gym.make(mlb_nav_env.ENV_ID, layout="thesis")
    policy = PurePursuit.for_env(env)
    for query in ("long", "medium", "short"):
        ep = rollout(env, policy, seed=0, options={"query": query})
        assert ep.success and not ep.collision, query


def test_pure_pursuit_reads_dict_observations_too():
    flat = gym.make(mlb_nav_env.ENV_ID, layout="open")
    dct = gym.make(mlb_nav_env.ENV_ID, layout="open", observation="dict")
    pf, pd = PurePursuit.for_env(flat), PurePursuit.for_env(dct)
    of, _ = flat.reset(seed=5)
    od, _ = dct.reset(seed=5)
    for _ in range(50):
        np.testing.assert_array_equal(pf(of), pd(od))
        of, *_ = flat.step(pf(of))
        od, *_ = dct.step(pd(od))
    action, state = pf.predict(np.stack([of, of]))
    assert action.shape == (2, 2) and state is None
