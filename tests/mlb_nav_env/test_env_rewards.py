"""Reward terms: their sum, their meaning, their coefficients, and episode ends."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mlb_nav_env import MLBWarehouseEnv, PurePursuit

TERMS = ("reward_progress", "reward_cross_track", "reward_time", "reward_goal",
         "reward_collision")


def drive(env, policy, seed, options=None):
    obs, info = env.reset(seed=seed, options=options)
    infos, rewards = [info], []
    terminated = False
    while not terminated and len(rewards) < 3000:
        obs, reward, terminated, truncated, info = env.step(policy(obs))
        assert truncated is False  # the env itself never truncates
        rewards.append(reward)
        infos.append(info)
    return rewards, infos


def test_reward_is_the_sum_of_its_terms_and_progress_telescopes():
    env = MLBWarehouseEnv()
    rewards, infos = drive(env, PurePursuit.for_env(env), seed=11)
    for r, info in zip(rewards, infos[1:], strict=True):
        assert isinstance(r, float)
        assert r == pytest.approx(sum(info[t] for t in TERMS), abs=1e-12)
        assert info["reward_time"] == -env.config.time_penalty
        assert info["reward_cross_track"] == pytest.approx(
            -env.config.cross_track_penalty
            * min(abs(info["cross_track_error"]), env.config.cross_track_range))
    last = infos[-1]
    assert last["is_success"] and not last["collision"]
    assert last["reward_goal"] == env.config.goal_reward
    assert all(i["reward_goal"] == 0 for i in infos[:-1])
    progress = sum(i["reward_progress"] for i in infos[1:])
    assert progress == pytest.approx(env.world.arc_length, abs=1e-9)
    # Arrived: within the goal tolerance of the end of the path.
    assert env.world.arc_length >= last["path_length"] - env.config.goal_tolerance - 1e-9
    assert last["distance_to_goal"] <= env.config.goal_tolerance


def test_collision_ends_the_episode_with_its_penalty():
    env = MLBWarehouseEnv(collision_penalty=7.5)
    for seed in range(20):
        _, infos = drive(env, lambda obs: np.array([1.0, 0.0], np.float32), seed)
        if infos[-1]["collision"]:
            break
    else:
        pytest.fail("driving straight at full speed never hit anything")
    last = infos[-1]
    assert not last["is_success"] and last["reward_collision"] == -7.5
    assert all(i["reward_collision"] == 0 for i in infos[:-1])
    x, y, _ = env.world.pose
    assert env.world.collides_at(x, y)


def test_coefficients_scale_the_terms():
    base = MLBWarehouseEnv()
    scaled = MLBWarehouseEnv(progress_reward=2.0, cross_track_penalty=0.3, time_penalty=0.05)
    policy = PurePursuit.for_env(base)
    _, a = drive(base, policy, seed=3)
    _, b = drive(scaled, policy, seed=3)
    for x, y in zip(a[1:], b[1:], strict=True):
        assert y["reward_progress"] == pytest.approx(2.0 * x["reward_progress"])
        assert y["reward_cross_track"] == pytest.approx(3.0 * x["reward_cross_track"])
        assert y["reward_time"] == -0.05


def box_costmap(w=120, h=50, res=0.1):
    import planners

    occ = np.zeros((h, w), bool)
    occ[[0, -1], :] = True
    occ[:, [0, -1]] = True
    return planners.Costmap.from_occupancy(occ, resolution=res)


def test_going_backwards_along_the_path_costs_progress():
    env = MLBWarehouseEnv(layout=box_costmap())
    env.reset(seed=0, options={"start": (1.55, 2.45), "goal": (10.05, 2.45), "heading": 0.0})
    for _ in range(30):
        *_, info = env.step(np.array([0.0, 0.0], np.float32))  # half speed, straight on
        assert info["reward_progress"] >= -1e-12
    ahead = env.world.arc_length
    assert ahead > 1.0
    while abs(math.remainder(env.world.pose[2] - math.pi, 2 * math.pi)) > 0.1:
        env.step(np.array([-1.0, 1.0], np.float32))  # turn on the spot
    gains = [env.step(np.array([0.0, 0.0], np.float32))[-1]["reward_progress"]
             for _ in range(10)]
    assert sum(gains) < -0.3
    assert env.world.arc_length < ahead


def test_cross_track_penalty_is_capped():
    env = MLBWarehouseEnv(layout=box_costmap(w=200, h=120))
    env.reset(seed=0, options={"start": (1.55, 1.55), "goal": (18.05, 1.55),
                               "heading": math.pi / 2})
    for _ in range(60):  # straight up, away from the path along y = 1.55
        *_, info = env.step(np.array([1.0, 0.0], np.float32))
    assert info["cross_track_error"] > env.config.cross_track_range
    assert info["reward_cross_track"] == pytest.approx(
        -env.config.cross_track_penalty * env.config.cross_track_range)


def test_info_keys(make_env):
    env = make_env()
    _, info = env.reset(seed=0)
    step_keys = {"is_success", "collision", "distance_to_goal", "cross_track_error",
                 "path_length", "planner", "expansions", *TERMS}
    assert step_keys <= set(info)
    assert {"planning_time", "preprocessing_time", "layout", "start", "goal"} <= set(info)
    assert info["distance_to_goal"] == pytest.approx(math.dist(info["start"], info["goal"]))
    assert info["path_length"] >= info["distance_to_goal"] - 1e-9
    assert info["expansions"] > 0 and info["planning_time"] > 0
    _, _, _, _, info = env.step(np.zeros(2, np.float32))
    assert set(info) == step_keys
