"""Same seed and actions: identical observations, rewards and infos, in one process and
across processes (the planner's wall-clock timings, reset info only, aside)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
from nav_runs import TIMING_KEYS, digest, record

HERE = Path(__file__).parent


def test_same_seed_same_run_within_a_process():
    a, b = record(), record()
    assert len(a) == len(b)
    for x, y in zip(a, b, strict=True):
        assert x[0] == y[0]
        np.testing.assert_array_equal(x[1], y[1])
        assert x[2:] == y[2:]
    assert digest(a) == digest(b)


def test_different_seeds_differ():
    assert digest(record(seeds=(0,))) != digest(record(seeds=(1,)))


def test_same_seed_same_run_across_processes():
    here = digest(record())
    outs = [
        subprocess.run([sys.executable, str(HERE / "nav_runs.py")], capture_output=True,
                       text=True, timeout=300, cwd=HERE)
        for _ in range(2)
    ]
    for out in outs:
        assert out.returncode == 0, out.stderr
    assert outs[0].stdout.strip() == outs[1].stdout.strip() == here


def test_only_the_reset_info_carries_timings(make_env):
    env = make_env()
    _, info = env.reset(seed=0)
    assert all(k in info for k in TIMING_KEYS)
    _, _, _, _, info = env.step(np.zeros(2, np.float32))
    assert not any(k in info for k in TIMING_KEYS)


def test_seeding_once_then_np_random(make_env):
    env = make_env()
    obs1, _ = env.reset(seed=7)
    obs2, _ = env.reset()
    env.reset(seed=7)
    obs3, _ = env.reset()
    np.testing.assert_array_equal(obs2, obs3)
    assert not np.array_equal(obs1, obs2)
