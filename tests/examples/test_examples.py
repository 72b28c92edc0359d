"""Every example runs headless at a tiny size, as a user runs it: ``python examples/x.py``
in a fresh process (one mechanism for all of them).

The process imports this tree's packages (``PYTHONPATH`` = the repository root), not
whatever copy happens to be installed in the environment.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def run_example(name: str, *args: str, timeout: float = 600) -> str:
    """Run ``examples/<name>.py args`` from the repository root; its stdout (fails with
    the end of its stderr when it exits non-zero)."""
    env = {**os.environ, "SDL_VIDEODRIVER": "dummy", "SDL_AUDIODRIVER": "dummy",
           "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    out = subprocess.run([sys.executable, f"examples/{name}.py", *args], cwd=ROOT,
                         capture_output=True, text=True, timeout=timeout, env=env)
    assert out.returncode == 0, out.stderr[-3000:]
    return out.stdout


def test_every_example_has_a_smoke_test():
    tested = {n[len("test_"):] for n in globals() if n.startswith("test_")}
    assert {p.stem for p in (ROOT / "examples").glob("*.py")} <= tested


def test_scripted_controller(tmp_path):
    png = tmp_path / "frame.png"
    out = run_example("scripted_controller", "--episodes", "3", "--layout", "thesis",
                      "--query", "short", "--snapshot", str(png), "--snapshot-step", "10")
    assert "success 100.0%" in out
    assert png.stat().st_size > 10_000


def test_train_sb3(tmp_path):
    model = tmp_path / "ppo.zip"
    out = run_example("train_sb3", "--timesteps", "256", "--n-envs", "2",
                      "--eval-episodes", "1", "--layout", "open", "--save", str(model))
    assert "PPO: success" in out and "pure pursuit: success" in out
    assert model.exists()


def test_dynamic_warehouse(tmp_path):
    png = tmp_path / "dynamic.png"
    out = run_example("dynamic_warehouse", "--episodes", "2", "--layout", "open",
                      "--agents", "4", "--snapshot", str(png), "--snapshot-step", "20")
    assert out.count("seed ") == 2 and "replans" in out
    assert png.stat().st_size > 10_000


def test_planner_comparison(tmp_path):
    out = run_example("planner_comparison", "--layouts", "open", "--repeats", "1",
                      "--out", str(tmp_path))
    assert "open short" in out
    assert len(list(tmp_path.glob("bench_open_*.png"))) == 3


def test_evaluate_planners(tmp_path):
    out = run_example("evaluate_planners", "--planners", "astar", "--episodes", "2",
                      "--layout", "open", "--workers", "1", "--out", str(tmp_path))
    assert "| astar | 2/2 (100%)" in out


def test_train_ppo(tmp_path):
    out = run_example("train_ppo", "--timesteps", "512", "--n-envs", "1", "--eval-freq", "512",
                      "--eval-episodes", "1", "--episodes", "1", "--layout", "open",
                      "--out", str(tmp_path))
    assert "| policy ppo.zip |" in out
    assert (tmp_path / "ppo.zip").is_file()


def test_train_fleet(tmp_path):
    out = run_example("train_fleet", "--timesteps", "1024", "--robots", "2", "--minutes", "0.3",
                      "--eval-episodes", "1", "--out", str(tmp_path))
    assert "| scripted | 1 |" in out and "| PPO | 1 |" in out
    assert (tmp_path / "fleet_ppo.zip").is_file() and (tmp_path / "curve.png").is_file()
    dag = tmp_path / "dagger"
    out = run_example("train_fleet", "--method", "dagger", "--train-robots", "2",
                      "--bc-episodes", "1", "--rounds", "1", "--episodes-per-round", "1",
                      "--minutes", "0.2", "--epochs", "1", "--val-episodes", "1",
                      "--val-minutes", "0.1", "--eval-robots", "2", "--eval-episodes", "1",
                      "--eval-minutes", "0.1", "--out", str(dag), "--card",
                      str(dag / "card.json"))
    assert "| scripted | 1 |" in out and "| policy | 1 |" in out and "kept round" in out
    assert (dag / "fleet_dagger.zip").is_file() and (dag / "curve.png").is_file()
    assert len((dag / "curve.csv").read_text().splitlines()) == 3  # header, 2 rounds


def test_train_dynamic(tmp_path):
    out = run_example("train_dynamic", "--bc-episodes", "1", "--rounds", "1",
                      "--episodes-per-round", "1", "--epochs", "1", "--validation", "1",
                      "--out", str(tmp_path), "--card", str(tmp_path / "card.json"))
    assert "kept round" in out and "scripted on the validation seeds" in out
    assert (tmp_path / "dagger_dynamic.zip").is_file()
    assert len((tmp_path / "curve.csv").read_text().splitlines()) == 3  # header, 2 rounds
    assert "loader" in (tmp_path / "card.json").read_text()


def test_train_rllib(tmp_path):
    # RLlib pins its own gymnasium: in the main venv the example must say how to get it;
    # the PPO iteration itself runs in make test-rllib (tests/rllib, .venv-rllib).
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT),
                                                        os.environ.get("PYTHONPATH", "")])}
    probe = subprocess.run([sys.executable, "-c", "import ray.rllib"], capture_output=True,
                           env=env)
    if probe.returncode == 0:
        out = run_example("train_rllib", "--iterations", "1", "--num-env-runners", "0",
                          "--train-batch-size", "256", "--minibatch-size", "64",
                          "--epochs", "1", "--net", "16", "--layout", "open",
                          "--max-episode-steps", "40", "--num-cpus", "2")
        assert out
        return
    ran = subprocess.run([sys.executable, "examples/train_rllib.py", "--iterations", "1"],
                         cwd=ROOT, capture_output=True, text=True, timeout=300, env=env)
    assert ran.returncode == 2 and "make install-rllib" in ran.stderr, ran.stderr[-2000:]
