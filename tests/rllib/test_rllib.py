"""RLlib (issue 17): one PPO iteration of examples/train_rllib.py on a local Ray with the
plain id ``MLBWarehouse-v0`` sampled by an env runner process, ``is_success`` logged.

RLlib pins its own gymnasium, so this runs in the venv ``make test-rllib`` builds
(``.venv-rllib``); in the main venv, where ``ray.rllib`` does not import, it is skipped."""

from __future__ import annotations

import json
import runpy
from pathlib import Path

import pytest

pytest.importorskip("ray.rllib", reason="RLlib runs in make test-rllib (.venv-rllib)")
pytest.importorskip("tree", reason="RLlib runs in make test-rllib (.venv-rllib)")

ROOT = Path(__file__).resolve().parents[2]


def test_one_ppo_iteration_with_the_plain_id_on_an_env_runner(tmp_path, monkeypatch):
    monkeypatch.setenv("RAY_AUTH_MODE", "disabled")
    example = runpy.run_path(str(ROOT / "examples" / "train_rllib.py"))
    out = tmp_path / "rllib.json"
    # ray.init(num_cpus=2) inside; one env runner process: the id must resolve there
    assert example["main"](["--iterations", "1", "--num-env-runners", "1",
                            "--train-batch-size", "256", "--minibatch-size", "64",
                            "--epochs", "1", "--net", "16", "--layout", "open",
                            "--max-episode-steps", "40", "--num-cpus", "2",
                            "--json", str(out)]) == 0
    (row,) = json.loads(out.read_text())["iterations"]
    assert row["env_steps"] >= 256 and row["steps_per_s"] > 0
    # episodes of 40 steps finished: the callback's success rate is there, in [0, 1]
    assert row["is_success"] is not None and 0.0 <= row["is_success"] <= 1.0
    assert row["episode_return_mean"] is not None


def test_the_env_creator_builds_the_registered_env():
    from mlb_nav_env.rllib import ENV_IDS, _Creator

    env = _Creator(ENV_IDS[0])({"layout": "open"})
    obs, _ = env.reset(seed=0)
    assert obs.shape == env.observation_space.shape == (37,)
    import pickle

    assert pickle.loads(pickle.dumps(_Creator(ENV_IDS[1]))).env_id == ENV_IDS[1]
