"""mlb-nav train at a tiny size; the shipped policy loads, acts and reaches goals."""

from __future__ import annotations

import json
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

from mlb_nav_env.cli import main
from mlb_nav_env.jobs._common import ENV_ID, load_policy
from mlb_nav_env.jobs.evaluate import evaluate_planners

POLICY = Path(__file__).resolve().parents[3] / "policies" / "ppo_mlb_warehouse.zip"


def test_train_tiny_with_normalisation(tmp_path, capsys):
    code = main(["train", "--timesteps", "1024", "--n-envs", "2", "--eval-freq", "512",
                 "--eval-episodes", "2", "--layout", "open", "--normalize", "--net", "16",
                 "--hyper", "n_steps=256", "--hyper", "batch_size=64", "--no-progress",
                 "--name", "tiny", "--out", str(tmp_path)])
    assert code == 0
    assert "best evaluation success" in capsys.readouterr().out
    for name in ("tiny.zip", "tiny.vecnormalize.pkl", "tiny_curve.png", "tiny_train.json"):
        assert (tmp_path / name).is_file(), name
    log = json.loads((tmp_path / "tiny_train.json").read_text())
    assert log["timesteps"] == [512, 1024]
    assert log["config"]["hyper"]["n_steps"] == 256
    policy = load_policy(tmp_path / "tiny.zip", {"layout": "open"})
    assert policy.normalizer is not None
    env = gym.make(ENV_ID, layout="open")
    obs, _ = env.reset(seed=0)
    assert policy(obs).shape == (2,)


def test_load_policy_rejects_missing_file(tmp_path):
    with pytest.raises(ValueError, match="no policy file"):
        load_policy(tmp_path / "nope.zip")


def test_shipped_policy_loads_and_acts():
    policy = load_policy(POLICY)
    env = gym.make(ENV_ID)
    obs, _ = env.reset(seed=1000)
    a = policy(obs)
    assert a.shape == (2,) and np.all(np.abs(a) <= 1.0 + 1e-6)
    rep = evaluate_planners(["mlb_astar"], episodes=4, seed=1000, policy=str(POLICY),
                            scripted=False)
    (s,) = rep.summaries()
    assert s.episodes == 4 and s.successes >= 3


def test_shipped_policy_card_matches_files():
    card = json.loads(POLICY.with_suffix(".json").read_text())
    assert card["model"] == POLICY.name
    assert card["evaluation"]["policy"]["success_rate"] >= 0.97
    assert card["evaluation"]["policy"]["collision_rate"] <= 0.01


def test_sac_option_trains(tmp_path):
    assert main(["train", "--algo", "sac", "--timesteps", "300", "--n-envs", "1",
                 "--eval-freq", "300", "--eval-episodes", "1", "--layout", "open", "--net",
                 "16", "--hyper", "learning_starts=100", "--no-progress",
                 "--out", str(tmp_path)]) == 0
    assert load_policy(tmp_path / "sac.zip").model.__class__.__name__ == "SAC"


def test_record_shipped_policy(tmp_path, capsys):
    assert main(["record", "--policy", str(POLICY), "--layout", "open", "--query", "short",
                 "--size", "200", "150", "--frame-every", "5", "--out", str(tmp_path)]) == 0
    assert "ppo_mlb_warehouse.zip on open" in capsys.readouterr().out
    assert (tmp_path / "episode.gif").is_file()
