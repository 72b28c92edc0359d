"""examples/train_fleet.py runs at a tiny size (parameter-shared PPO through SuperSuit)."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]


def test_train_fleet_example(tmp_path, capsys):
    pytest.importorskip("supersuit")
    spec = importlib.util.spec_from_file_location("train_fleet",
                                                  ROOT / "examples" / "train_fleet.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    assert mod.main(["--timesteps", "1024", "--robots", "2", "--minutes", "0.3",
                     "--eval-episodes", "1", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "| scripted | 1 |" in out and "| PPO | 1 |" in out
    assert (tmp_path / "fleet_ppo.zip").is_file() and (tmp_path / "curve.png").is_file()
