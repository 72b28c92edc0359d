"""The job examples run at tiny sizes (headless)."""

from __future__ import annotations

import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _main(name):
    spec = importlib.util.spec_from_file_location(name, ROOT / "examples" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod.main


def test_planner_comparison(tmp_path, capsys):
    assert _main("planner_comparison")(["--layouts", "open", "--repeats", "1",
                                        "--out", str(tmp_path)]) == 0
    assert "open short" in capsys.readouterr().out
    assert len(list(tmp_path.glob("bench_open_*.png"))) == 3


def test_evaluate_planners(tmp_path, capsys):
    assert _main("evaluate_planners")(["--planners", "astar", "--episodes", "2", "--layout",
                                       "open", "--workers", "1", "--out", str(tmp_path)]) == 0
    assert "| astar | 2/2 (100%)" in capsys.readouterr().out


def test_train_ppo(tmp_path, capsys):
    assert _main("train_ppo")(["--timesteps", "512", "--n-envs", "1", "--eval-freq", "512",
                               "--eval-episodes", "1", "--episodes", "1", "--layout", "open",
                               "--out", str(tmp_path)]) == 0
    assert "| policy ppo.zip |" in capsys.readouterr().out
    assert (tmp_path / "ppo.zip").is_file()
