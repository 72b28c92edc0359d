"""mlb-nav train shorter than --eval-freq (issue 13): it succeeds with an empty curve,
leaves no empty checkpoint folder and never reads an earlier run's evaluation log."""

from __future__ import annotations

import json

import numpy as np

from mlb_nav_env.cli import main


def test_a_run_shorter_than_eval_freq_succeeds_with_an_empty_curve(tmp_path, capsys) -> None:
    out = tmp_path / "o2"
    out.mkdir()
    # An earlier run's log and checkpoint: must not be taken for this run's.
    np.savez(out / "evaluations.npz", timesteps=np.array([999]), results=np.ones((1, 2)))
    (out / "ppo_best").mkdir()
    (out / "ppo_best" / "best_model.zip").write_bytes(b"stale")
    code = main(["train", "--timesteps", "64", "--n-envs", "1", "--layout", "open",
                 "--no-progress", "--out", str(out)])
    assert code == 0
    printed = capsys.readouterr().out
    assert "no evaluation ran" in printed
    # no checkpoint folder (no checkpoint was due) and no evaluations.npz
    assert sorted(p.name for p in out.iterdir()) == ["monitor", "ppo.zip", "ppo_curve.png",
                                                      "ppo_last.zip", "ppo_train.json"]
    assert sorted(p.name for p in (out / "monitor").iterdir()) == ["0.monitor.csv",
                                                                   "eval.monitor.csv"]
    log = json.loads((out / "ppo_train.json").read_text())
    assert log["timesteps"] == [] and log["success_rate"] == []
    assert (out / "ppo.zip").stat().st_size > 10_000  # the last model, not the stale file
