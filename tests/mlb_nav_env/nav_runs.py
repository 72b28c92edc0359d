"""A seeded run of the environment, digested, for the determinism tests (also run in
subprocesses: ``python nav_runs.py`` prints the digest)."""

from __future__ import annotations

import hashlib
import os
import sys

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")

import gymnasium as gym
import numpy as np

#: Info entries that are wall-clock times (reset info only).
TIMING_KEYS = ("planning_time", "preprocessing_time")


def record(seeds=(0, 1, 2), steps=150, **kwargs):
    """Observations, rewards, flags and infos (timings dropped) of a seeded run."""
    import mlb_nav_env  # noqa: F401

    env = gym.make("MLBWarehouse-v0", **kwargs)
    out = []
    for seed in seeds:
        rng = np.random.default_rng(seed)
        obs, info = env.reset(seed=seed)
        out.append(("reset", obs, {k: v for k, v in info.items() if k not in TIMING_KEYS}))
        for _ in range(steps):
            action = rng.uniform(-1.2, 1.2, 2).astype(np.float32)  # some out of range
            action[0] = abs(action[0])  # mostly forward, so episodes last
            obs, reward, terminated, truncated, info = env.step(action)
            out.append(("step", obs, reward, terminated, truncated, info))
            if terminated or truncated:
                obs, info = env.reset()
                out.append(("reset", obs, {k: v for k, v in info.items() if k not in TIMING_KEYS}))
    env.close()
    return out


def digest(run) -> str:
    h = hashlib.sha256()
    for item in run:
        for part in item:
            if isinstance(part, np.ndarray):
                h.update(part.tobytes())
            elif isinstance(part, dict):
                h.update(repr(sorted(part.items())).encode())
            else:
                h.update(repr(part).encode())
    return h.hexdigest()


if __name__ == "__main__":
    print(digest(record()))
    sys.stdout.flush()
