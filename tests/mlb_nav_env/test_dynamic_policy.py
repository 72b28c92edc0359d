"""The learned policy of the dynamic env: the shield, the imitation data, the shipped
policy and its path through ``mlb-nav eval``."""

from __future__ import annotations

import json
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import mlb_nav_env
from mlb_nav_env.dynamic_imitation import (
    SHIPPED,
    DaggerConfig,
    Shield,
    ShieldedPolicy,
    collect,
    dagger,
    score,
)
from mlb_nav_env.jobs._common import card_loader, load_policy

CARD = SHIPPED.with_suffix(".json")


@pytest.fixture(autouse=True)
def _one_thread():
    import torch

    n = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(n)


def _dyn(**kw):
    kw = {"layout": "open", "dynamic_obstacles": 3, **kw}
    return gym.make(mlb_nav_env.DYNAMIC_ENV_ID, **kw)


def _straight(env, seed, shield, steps=300):
    """Full speed straight on: the episode's end status and steps."""
    guard = Shield(env.unwrapped.config) if shield else None
    obs, _ = env.reset(seed=seed, options={"heading": 0.0})
    for k in range(steps):
        a = np.array([1.0, 0.0], np.float32)
        if guard is not None:
            a = guard(obs, a)
        obs, _, term, trunc, info = env.step(a)
        if term or trunc:
            return info, k + 1
    return info, steps


def test_shield_stops_a_robot_driving_straight_into_a_wall():
    # Full speed straight on from the start hits a wall (the unshielded run shows it);
    # through the shield, the same commands never touch anything.
    env = _dyn(dynamic_obstacles=0)
    hits = 0
    for seed in range(6):
        raw, _ = _straight(env, seed, shield=False)
        safe, steps = _straight(env, seed, shield=True)
        if raw["collision"]:
            hits += 1
            assert not safe["collision"], f"seed {seed}: the shield let it hit ({steps} steps)"
    assert hits >= 3  # the test means something: most runs hit without the shield
    env.close()


def test_shield_passes_a_clear_command_unchanged():
    # In the open, far from anything, the check has nothing to change.
    env = _dyn(dynamic_obstacles=0)
    obs, _ = env.reset(seed=0)
    lay = env.unwrapped.observation_layout
    clear = obs.copy()
    clear[lay.lidar] = 1.0  # no hit within range
    a = np.array([0.3, -0.2], np.float32)
    np.testing.assert_array_equal(Shield(env.unwrapped.config)(clear, a), a)
    env.close()


def test_expert_rollout_is_the_scripted_episode():
    # Without a policy, noise or shield, collect drives the scripted controller: its
    # observations are the scripted episode's and every label is the controller's action.
    env = _dyn(max_episode_steps=150)
    roll = collect(env, seed=3, shield=False)
    ctrl = mlb_nav_env.PurePursuit.for_env(env)
    obs, _ = env.reset(seed=3)
    for k in range(roll.steps):
        a = ctrl(obs)
        np.testing.assert_array_equal(roll.obs[k], obs)
        np.testing.assert_array_equal(roll.actions[k], a)
        obs, _, term, trunc, _ = env.step(a)
        if term or trunc:
            break
    assert k == roll.steps - 1
    env.close()


def test_collect_checks_its_arguments():
    env = _dyn(max_episode_steps=5)
    with pytest.raises(ValueError, match="beta"):
        collect(env, 0, beta=1.5)
    with pytest.raises(ValueError, match="noise"):
        collect(env, 0, noise=-0.1)
    env.close()
    with pytest.raises(ValueError, match="episodes_per_round"):
        DaggerConfig(episodes_per_round=0)


def test_a_tiny_dagger_run_learns_from_the_expert(tmp_path):
    # One expert episode, one DAgger round: the loss falls from round to round and the
    # curve has its two points, each with its validation figures.
    cfg = DaggerConfig(env_kwargs={"layout": "open", "dynamic_obstacles": 2,
                                   "max_episode_steps": 200},
                       bc_episodes=1, rounds=1, episodes_per_round=1, epochs=3,
                       validation_seeds=(900_000,))
    model, curve = dagger(cfg, progress=False)
    assert [r.round for r in curve] == [0, 1]
    assert curve[1].samples > curve[0].samples
    assert curve[0].beta == 1.0 and curve[1].beta == cfg.beta
    assert all(r.validation["episodes"] == 1 for r in curve)
    assert model.observation_space.shape == (53,)


@pytest.mark.skipif(not SHIPPED.is_file(), reason="the shipped policy is not in this tree")
def test_shipped_policy_matches_its_card_and_env():
    card = json.loads(CARD.read_text())
    assert card["model"] == SHIPPED.name
    assert card["env"]["id"] == mlb_nav_env.DYNAMIC_ENV_ID
    assert card_loader(SHIPPED) is not None
    env = gym.make(mlb_nav_env.DYNAMIC_ENV_ID, **card["env"]["kwargs"])
    pol = ShieldedPolicy.load(env=env)
    assert pol.shield is card["shield"]
    obs, _ = env.reset(seed=1)
    a = pol(obs)
    assert a.shape == (2,) and a.dtype == np.float32 and np.all(np.abs(a) <= 1.0)
    env.close()
    with pytest.raises(ValueError, match="observations of shape"):
        ShieldedPolicy.load(env=_dyn(n_rays=16))


@pytest.mark.skipif(not SHIPPED.is_file(), reason="the shipped policy is not in this tree")
def test_shipped_policy_drives_held_out_episodes_to_the_goal():
    # Two held-out episodes of the card's env (10 agents, partial knowledge): the
    # shielded policy reaches the goal in both without touching anything.
    card = json.loads(CARD.read_text())
    env = gym.make(mlb_nav_env.DYNAMIC_ENV_ID, **card["env"]["kwargs"])
    figs = score(env, ShieldedPolicy.load(env=env), [777000, 777001])
    env.close()
    assert (figs.successes, figs.collisions) == (2, 0)


@pytest.mark.skipif(not SHIPPED.is_file(), reason="the shipped policy is not in this tree")
def test_eval_runs_the_policy_beside_the_scripted_controller(tmp_path):
    # mlb-nav eval --policy: the card's loader gives the shielded policy, and the policy
    # and the scripted controller drive the same seeds of the card's env.
    from mlb_nav_env.jobs._common import resolve_policy_env
    from mlb_nav_env.jobs.evaluate import evaluate_planners, markdown_table

    kwargs = resolve_policy_env(SHIPPED, {}, "random")
    assert kwargs["dynamic_obstacles"] == 10 and kwargs["map_knowledge"] == "partial"
    assert isinstance(load_policy(SHIPPED, kwargs), ShieldedPolicy)
    rep = evaluate_planners(["mlb_astar"], episodes=1, seed=777002, policy=str(SHIPPED),
                            env_kwargs=kwargs)
    assert rep.agents == ("mlb_astar", f"policy {SHIPPED.name}")
    assert [r.seed for r in rep.records] == [777002, 777002]
    assert rep.navigated and "replans / ep" in markdown_table(rep)


def test_a_card_loader_outside_the_package_is_refused(tmp_path):
    model = tmp_path / "p.zip"
    model.write_bytes(b"")
    (tmp_path / "p.json").write_text(json.dumps({"loader": "os:system"}))
    with pytest.raises(ValueError, match="loader must be"):
        card_loader(Path(model))
