"""The examples and the benchmark run headless (smoke tests, small sizes)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def run(*args, timeout=600):
    env = {**os.environ, "SDL_VIDEODRIVER": "dummy", "SDL_AUDIODRIVER": "dummy"}
    out = subprocess.run([sys.executable, *args], cwd=ROOT, capture_output=True, text=True,
                         timeout=timeout, env=env)
    assert out.returncode == 0, out.stderr[-3000:]
    return out.stdout


def test_scripted_controller_example(tmp_path):
    png = tmp_path / "frame.png"
    out = run("examples/scripted_controller.py", "--episodes", "3", "--layout", "thesis",
              "--query", "short", "--snapshot", str(png), "--snapshot-step", "10")
    assert "success 100.0%" in out
    assert png.stat().st_size > 10_000


def test_sb3_training_example(tmp_path):
    model = tmp_path / "ppo.zip"
    out = run("examples/train_sb3.py", "--timesteps", "256", "--n-envs", "2",
              "--eval-episodes", "1", "--layout", "open", "--save", str(model))
    assert "PPO: success" in out and "pure pursuit: success" in out
    assert model.exists()


def test_benchmark_quick_run():
    out = run("-m", "benchmarks.env", "--quick", "--skip-fine")
    for key in ("CartPole-v1 steps/s", "MLBWarehouse-v0 / CartPole-v1", "reset, random pool",
                "rgb_array frames/s", "RSS growth"):
        assert key in out, key


def test_dynamic_warehouse_example(tmp_path):
    png = tmp_path / "dynamic.png"
    out = run("examples/dynamic_warehouse.py", "--episodes", "2", "--layout", "open",
              "--agents", "4", "--snapshot", str(png), "--snapshot-step", "20")
    assert out.count("seed ") == 2 and "replans" in out
    assert png.stat().st_size > 10_000


def test_dynamic_benchmark_smoke_run(tmp_path):
    out_json = tmp_path / "dyn.json"
    out = run("-m", "benchmarks.dynamic", "--episodes", "1", "--agents", "3", "--knowledge",
              "partial", "--workers", "1", "--layout", "open", "--seed", "7",
              "--out", str(out_json))
    assert "seeds 7..7" in out
    for setting in ("no replanning", "dijkstra", "astar", "bidirectional_astar",
                    "mlb_astar", "dstar_lite"):
        assert f"| 3 | partial | {setting} | 1 |" in out
    again = run("-m", "benchmarks.dynamic", "--report", str(out_json))
    assert "Dijkstra / MLB A*" in again
