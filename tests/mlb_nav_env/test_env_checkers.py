"""Gymnasium's and Stable-Baselines3's environment checkers pass without warnings."""

from __future__ import annotations

import warnings

import pytest
from gymnasium.utils.env_checker import check_env


@pytest.mark.parametrize("observation", ["flat", "dict"])
def test_gymnasium_check_env_without_warnings(make_env, observation):
    env = make_env(observation=observation, layout="open")
    # check_env also makes the env in every render mode through its spec (human included).
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped)


def test_gymnasium_check_env_on_the_wrapped_env_only_notes_the_wrappers(make_env):
    env = make_env()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env)
    messages = [str(w.message) for w in caught]
    assert len(messages) == 1 and "different from the unwrapped version" in messages[0]


@pytest.mark.parametrize("observation", ["flat", "dict"])
def test_sb3_check_env_without_warnings(make_env, observation):
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    env = make_env(observation=observation)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sb3_check_env(env, warn=True)
