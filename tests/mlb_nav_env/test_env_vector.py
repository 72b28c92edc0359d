"""Vector environments: gymnasium.make_vec (sync, async under spawn and forkserver) and
Stable-Baselines3's SubprocVecEnv with 4 environments."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

ID = "mlb_nav_env:MLBWarehouse-v0"  # importable in fresh subprocesses


def run_vec(env, steps=60, seed=3):
    rng = np.random.default_rng(seed)
    obs, infos = env.reset(seed=seed)
    out = [obs.copy()]
    rewards = []
    for _ in range(steps):
        actions = rng.uniform(0, 1, (env.num_envs, 2)).astype(np.float32)
        obs, reward, _, _, infos = env.step(actions)
        out.append(obs.copy())
        rewards.append(reward.copy())
    return np.array(out), np.array(rewards), infos


def test_make_vec_sync_and_async_agree():
    sync = gym.make_vec(ID, num_envs=3, vectorization_mode="sync", layout="open")
    try:
        obs_s, rew_s, infos = run_vec(sync)
    finally:
        sync.close()
    assert obs_s.shape == (61, 3, 37) and rew_s.shape == (60, 3)
    assert "is_success" in infos and "reward_progress" in infos
    for context in ("spawn", "forkserver"):
        env = gym.make_vec(ID, num_envs=3, vectorization_mode="async",
                           vector_kwargs={"context": context}, layout="open")
        try:
            obs_a, rew_a, _ = run_vec(env)
        finally:
            env.close()
        np.testing.assert_array_equal(obs_a, obs_s)
        np.testing.assert_array_equal(rew_a, rew_s)


@pytest.mark.parametrize("start_method", ["forkserver"])
def test_sb3_subproc_vec_env_with_4_envs(start_method):
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import SubprocVecEnv

    venv = make_vec_env(ID, n_envs=4, seed=0, vec_env_cls=SubprocVecEnv,
                        vec_env_kwargs={"start_method": start_method})
    try:
        obs = venv.reset()
        assert obs.shape == (4, 37) and obs.dtype == np.float32
        rng = np.random.default_rng(0)
        dones_seen = 0
        for _ in range(200):
            obs, rewards, dones, infos = venv.step(rng.uniform(-1, 1, (4, 2)).astype(np.float32))
            assert obs.shape == (4, 37) and rewards.shape == (4,)
            assert len(infos) == 4 and all("distance_to_goal" in i for i in infos)
            dones_seen += int(dones.sum())
        assert dones_seen > 0  # random driving ends episodes; SB3 resets them itself
        assert [c.n_rays for c in venv.get_attr("config")] == [16] * 4
    finally:
        venv.close()
