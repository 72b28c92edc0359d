"""Seeded dynamic episodes, digested step by step, for the test that speed work never
changes an episode (``test_dynamic_reference.py``).

The actions are the scripted controller's, recorded once with the episodes and stored
with them, so the reference depends on the environment and its navigation stack only.
``python tests/mlb_nav_env/dynamic_runs.py`` rewrites ``data/dynamic_reference.npz``:
do that only for a change meant to change episodes (and say so in its commit).
"""

from __future__ import annotations

import hashlib
import os
import sys
from pathlib import Path

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")

import gymnasium as gym
import numpy as np

REFERENCE = Path(__file__).resolve().with_name("data") / "dynamic_reference.npz"
#: Info entries that are wall-clock times (reset info only).
TIMING_KEYS = ("planning_time", "preprocessing_time")
#: (name, env keyword arguments, seeds): every knowledge mode, 0/10/20 agents, D* Lite.
CASES = (
    ("static_only_10", {"map_knowledge": "static_only"}, (777000, 777001, 777011)),
    ("full_10", {"map_knowledge": "full"}, (777002, 777003, 777010)),
    ("partial_10", {"map_knowledge": "partial"}, (777004, 777005, 777017)),
    ("partial_20", {"map_knowledge": "partial", "dynamic_obstacles": 20}, (777006,)),
    ("full_20", {"map_knowledge": "full", "dynamic_obstacles": 20}, (777007,)),
    ("static_only_0", {"map_knowledge": "static_only", "dynamic_obstacles": 0}, (777008,)),
    ("dstar_partial_10", {"map_knowledge": "partial", "planner": "dstar_lite"}, (777009, 777012)),
)
MAX_STEPS = 800


def _digest(*parts) -> str:
    h = hashlib.sha256()
    for part in parts:
        if isinstance(part, np.ndarray):
            h.update(part.tobytes())
        elif isinstance(part, dict):
            h.update(repr(sorted((k, v) for k, v in part.items()
                                 if k not in TIMING_KEYS)).encode())
        else:
            h.update(repr(part).encode())
    return h.hexdigest()[:16]


def make_env(kwargs: dict) -> gym.Env:
    import mlb_nav_env

    return gym.make(mlb_nav_env.DYNAMIC_ENV_ID, **kwargs)


def record(kwargs: dict, seed: int) -> tuple[np.ndarray, list[str]]:
    """The scripted controller's actions of one episode (at most MAX_STEPS) and the
    digests of the reset and of every step (observation, reward, flags, info, pose)."""
    import mlb_nav_env

    env = make_env(kwargs)
    policy = mlb_nav_env.PurePursuit.for_env(env)
    obs, info = env.reset(seed=seed)
    digests = [_digest(obs, info, env.unwrapped.world.state)]
    actions = []
    for _ in range(MAX_STEPS):
        a = np.asarray(policy(obs), dtype=np.float32)
        actions.append(a)
        obs, reward, terminated, truncated, info = env.step(a)
        digests.append(_digest(obs, reward, terminated, truncated, info,
                               env.unwrapped.world.state))
        if terminated or truncated:
            break
    env.close()
    return np.array(actions, dtype=np.float32).reshape(-1, 2), digests


def replay(kwargs: dict, seed: int, actions: np.ndarray) -> list[str]:
    """The digests of the episode of ``seed`` driven by ``actions``."""
    env = make_env(kwargs)
    obs, info = env.reset(seed=seed)
    digests = [_digest(obs, info, env.unwrapped.world.state)]
    for a in actions:
        obs, reward, terminated, truncated, info = env.step(a)
        digests.append(_digest(obs, reward, terminated, truncated, info,
                               env.unwrapped.world.state))
        if terminated or truncated:
            break
    env.close()
    return digests


def main() -> None:
    out = {}
    for name, kwargs, seeds in CASES:
        for seed in seeds:
            actions, digests = record(kwargs, seed)
            out[f"{name}/{seed}/actions"] = actions
            out[f"{name}/{seed}/digests"] = np.array(digests)
            print(name, seed, len(actions), "steps", digests[-1])
            sys.stdout.flush()
    np.savez_compressed(REFERENCE, **out)


if __name__ == "__main__":
    main()
