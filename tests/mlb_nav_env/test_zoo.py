"""RL Zoo: the shipped hyperparameter files and ``python -m mlb_nav_env.zoo`` train, enjoy
and record_video end to end (issue 17)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from mlb_nav_env.zoo import HYPERPARAMS, prepare_argv

ROOT = Path(__file__).resolve().parents[2]
ZOO_ONLY = {"n_envs", "n_timesteps", "policy", "policy_kwargs"}


@pytest.mark.parametrize("algo", ["ppo", "sac"])
def test_hyperparameter_files_cover_both_envs_with_valid_arguments(algo):
    from stable_baselines3 import PPO, SAC

    from mlb_nav_env.jobs.train import check_hyper

    conf = yaml.safe_load(HYPERPARAMS[algo].read_text())
    assert set(conf) == {"MLBWarehouse-v0", "MLBWarehouseDynamic-v0"}
    for entry in conf.values():
        check_hyper(PPO if algo == "ppo" else SAC,
                    {k: v for k, v in entry.items() if k not in ZOO_ONLY})
        assert entry["policy_kwargs"] == "dict(net_arch=[128, 128])"


def test_the_ppo_entry_is_the_shipped_policys_recipe():
    card = json.loads((ROOT / "policies" / "ppo_mlb_warehouse.json").read_text())
    entry = yaml.safe_load(HYPERPARAMS["ppo"].read_text())["MLBWarehouse-v0"]
    assert {k: v for k, v in entry.items() if k not in ZOO_ONLY} == card["hyperparameters"]
    assert entry["n_envs"] == 4 and entry["n_timesteps"] == card["timesteps"]


def test_prepare_argv_quotes_bare_strings_and_adds_our_defaults():
    out = prepare_argv("train", ["--algo", "sac", "--env", "MLBWarehouse-v0", "--env-kwargs",
                                 "layout:thesis", "n_rays:16", "planner:'astar'"])
    i = out.index("--env-kwargs")
    assert out[i + 1:i + 4] == ["layout:'thesis'", "n_rays:16", "planner:'astar'"]
    assert out[out.index("--conf-file") + 1] == str(HYPERPARAMS["sac"])
    assert out[out.index("--num-threads") + 1] == "1"
    assert out[out.index("--gym-packages") + 1] == "mlb_nav_env"
    mine = prepare_argv("train", ["--num-threads", "2", "--conf-file", "x.yml"])
    assert mine.count("--num-threads") == 1 and mine.count("--conf-file") == 1
    assert "--gym-packages" not in prepare_argv("record_video", ["--env", "MLBWarehouse-v0"])


def _zoo(*args: str, cwd: Path) -> str:
    env = {**os.environ, "PYTHONPATH": str(ROOT), "SDL_VIDEODRIVER": "dummy",
           "SDL_AUDIODRIVER": "dummy"}
    r = subprocess.run([sys.executable, "-m", "mlb_nav_env.zoo", *args], cwd=cwd, env=env,
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    return r.stdout + r.stderr


def test_train_enjoy_and_record_video_through_the_shim(tmp_path):
    pytest.importorskip("rl_zoo3")
    env = ["--algo", "ppo", "--env", "MLBWarehouse-v0", "-f", "logs",
           "--env-kwargs", "layout:open", "max_episode_steps:40"]
    _zoo("train", *env, "-n", "256", "--eval-freq", "-1", "--seed", "0", "--vec-env",
         "dummy", "--hyperparams", "n_envs:1", "n_steps:64", "batch_size:64",
         "policy_kwargs:dict(net_arch=[16])", cwd=tmp_path)
    run = tmp_path / "logs" / "ppo" / "MLBWarehouse-v0_1"
    assert (run / "MLBWarehouse-v0.zip").is_file()
    # the zoo used our ppo.yml entry (gamma, n_epochs, ...) with the overrides above
    pairs = yaml.safe_load((run / "MLBWarehouse-v0" / "config.yml").read_text().replace(
        "!!python/object/apply:collections.OrderedDict", ""))[0]
    used = {k: v for k, v in pairs}
    assert used["n_steps"] == 64 and used["n_epochs"] == 10 and used["gae_lambda"] == 0.95
    text = _zoo("enjoy", *env, "--no-render", "-n", "100", cwd=tmp_path)
    assert "Mean reward" in text and "Success rate" in text
    _zoo("record_video", *env, "-n", "50", "-o", "videos", cwd=tmp_path)
    videos = list((tmp_path / "videos").glob("*.mp4"))
    assert len(videos) == 1 and videos[0].read_bytes()[4:8] == b"ftyp"
