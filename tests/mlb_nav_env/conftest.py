"""Fixtures of the environment's tests. pygame runs headless (dummy video and audio)."""

from __future__ import annotations

import os

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")

import gymnasium as gym
import numpy as np
import pytest

import mlb_nav_env


@pytest.fixture
def make_env():
    """``make_env(**kwargs)`` -> gymnasium.make("MLBWarehouse-v0", ...); closed afterwards."""
    made = []

    def make(**kwargs):
        env = gym.make(mlb_nav_env.ENV_ID, **kwargs)
        made.append(env)
        return env

    yield make
    for env in made:
        env.close()


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20240601)
