"""The soak (issue 13, "must hold"): 250 resets of the dynamic env stay within 50 MB.

Run in a subprocess so that the figure is this loop's alone (resident set size from
/proc, after a warm-up that builds the scene and compiles the kernels). Agents, pallets
and the navigation stack are on; the planner is A*, which keeps each reset near 50 ms
(MLB A* rebuilds landmark tables for every episode's pallets, 0.1 s a reset).
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

SOAK = r"""
import os, gymnasium as gym, mlb_nav_env
def rss_mb():
    return int(open("/proc/self/statm").read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20
env = gym.make(mlb_nav_env.DYNAMIC_ENV_ID, layout="open", dynamic_obstacles=4, pallets=2,
               planner="astar")
env.unwrapped.preload()
for s in range(10):
    env.reset(seed=s)
before = rss_mb()
for s in range(10, 260):
    env.reset(seed=s)
print(f"growth {rss_mb() - before:.1f} MB")
"""


@pytest.mark.skipif(not Path("/proc/self/statm").exists(), reason="needs /proc")
def test_250_dynamic_resets_stay_within_50_mb() -> None:
    root = Path(__file__).resolve().parents[2]
    env = {**os.environ, "PYTHONPATH": str(root), "SDL_VIDEODRIVER": "dummy",
           "SDL_AUDIODRIVER": "dummy", "OPENBLAS_NUM_THREADS": "1"}
    run = subprocess.run([sys.executable, "-c", SOAK], capture_output=True, text=True,
                         env=env, timeout=600)
    assert run.returncode == 0, run.stderr[-3000:]
    growth = float(run.stdout.split("growth ")[1].split(" MB")[0])
    assert growth < 50.0, run.stdout
