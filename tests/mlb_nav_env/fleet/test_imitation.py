"""The learned fleet policy: imitation of the scripted controller, and the shipped policy."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from mlb_nav_env import fleet
from mlb_nav_env.fleet.controller import FleetController
from mlb_nav_env.fleet.episodes import run_fleet_episode
from mlb_nav_env.fleet.imitation import (
    DaggerConfig,
    FleetPolicy,
    collect,
    compare,
    comparison_table,
    dagger,
    fit,
    new_model,
)

ROOT = Path(__file__).resolve().parents[3]
SHIPPED = ROOT / "policies" / "fleet_dagger_mapf.zip"
CARD = ROOT / "policies" / "fleet_dagger_mapf.json"


@pytest.fixture(autouse=True)
def _one_thread():
    import torch

    n = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(n)


def _env(robots: int = 3, seconds: float = 6.0, **kw):
    return fleet.parallel_env(robots=robots, coordination="mapf", time_limit=seconds, **kw)


def test_expert_rollout_is_the_scripted_episode():
    # Without a policy, collect drives the scripted controller: the same episode as
    # run_fleet_episode's, and every label is the controller's action at that state.
    roll = collect(_env(3, 30.0), seed=4)
    ep = run_fleet_episode(_env(3, 30.0), 4)
    assert (roll.tasks, roll.robot_pairs, roll.collisions_shelf) == (
        ep.tasks, ep.robot_pairs, ep.collisions_shelf)
    assert roll.obs.shape == (3 * ep.steps, 65) and roll.actions.shape == (3 * ep.steps, 2)
    env = _env(3, 30.0)
    env.reset(seed=4)
    ctrl = FleetController(env)
    for k in range(20):  # replay: the observations and labels of the first 20 steps
        a = ctrl.array().copy()
        np.testing.assert_array_equal(roll.obs[3 * k:3 * k + 3], env.world.obs)
        np.testing.assert_allclose(roll.actions[3 * k:3 * k + 3], a, rtol=1e-6, atol=1e-7)
        env.step_array(a)


def test_noise_changes_the_driving_not_the_labels():
    env = _env(2, 5.0)
    clean = collect(env, seed=1)
    noisy = collect(env, seed=1, noise=0.5, rng=0)
    assert noisy.obs.shape == clean.obs.shape
    assert not np.array_equal(noisy.obs, clean.obs)  # it drove elsewhere
    env.reset(seed=1)  # the first observation is the same; its label the clean action
    np.testing.assert_allclose(noisy.actions[:2], FleetController(env).array(), atol=1e-7)


def test_fit_clones_the_labels():
    roll = collect(_env(2, 6.0), seed=2)
    model = new_model({"coordination": "mapf", "robots": 2}, seed=0)
    pol = FleetPolicy(model)
    before = np.mean((pol.predict(roll.obs) - roll.actions) ** 2)
    losses = fit(model, roll.obs, roll.actions, epochs=60, batch_size=64,
                 learning_rate=3e-3)
    after = np.mean((pol.predict(roll.obs) - roll.actions) ** 2)
    assert losses[-1] < losses[0] and after < 0.2 * before


def test_dagger_runs_its_rounds_and_mixes_in_the_policy():
    seen = []
    cfg = DaggerConfig(env_kwargs={"coordination": "mapf", "time_limit": 3.0}, robots=(2, 3),
                       bc_episodes=1, rounds=2, episodes_per_round=1, epochs=1, beta=0.5)
    model, curve = dagger(cfg, evaluate=lambda p: seen.append(p) or {"x": 1.0},
                          progress=False)
    assert [c.round for c in curve] == [0, 1, 2] and len(seen) == 3
    assert [c.beta for c in curve] == [1.0, 0.5, 0.25]
    # 30 steps per episode; episodes alternate 2 and 3 robots
    assert [c.samples for c in curve] == [60, 150, 210]
    assert all(c.eval == {"x": 1.0} for c in curve)
    assert model.observation_space.shape == (65,)


def test_bad_input():
    with pytest.raises(ValueError, match="beta"):
        collect(_env(), 0, beta=1.5)
    with pytest.raises(ValueError, match="noise"):
        collect(_env(), 0, noise=-1.0)
    with pytest.raises(ValueError, match="no fleet policy file"):
        FleetPolicy.load(ROOT / "policies" / "nope.zip")
    with pytest.raises(ValueError, match="robots"):
        DaggerConfig(robots=())
    with pytest.raises(ValueError, match="robots="):
        DaggerConfig(env_kwargs={"robots": 3})
    with pytest.raises(ValueError, match="one length"):
        fit(new_model({"robots": 2}), np.zeros((3, 65), np.float32), np.zeros((2, 2)))
    with pytest.raises(ValueError, match="seed"):
        compare(FleetPolicy(new_model({"robots": 2})), [])
    pol = FleetPolicy(new_model({"robots": 2}))
    env = _env(2, neighbours=2)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="observations of shape"):
        pol.array(env)


def test_shipped_policy_loads_and_drives():
    pol = FleetPolicy.load(SHIPPED)
    env = _env(4, 10.0)
    env.reset(seed=3)
    start = env.world.positions.copy()
    ep = run_fleet_episode(env, 3, controller=pol)
    assert ep.steps == 100
    assert np.linalg.norm(env.world.positions - start, axis=1).max() > 1.0  # it moves
    assert ep.robot_pairs == 0 and ep.collisions_shelf == 0


def test_shipped_card_short_run_reproduces():
    # The card's short run (10 robots, 2 simulated minutes) replayed: same tasks and
    # contacts (one torch thread on CPU; the figures are those of the card's machine).
    card = json.loads(CARD.read_text())
    short = card["short_run"]
    pol = FleetPolicy.load(SHIPPED)
    env = fleet.parallel_env(robots=short["robots"], time_limit=short["minutes"] * 60.0,
                             **card["env"]["kwargs"])
    ep = run_fleet_episode(env, short["seed"], controller=pol)
    assert abs(ep.tasks - short["tasks"]) <= 1
    assert (ep.robot_pairs, ep.collisions_shelf) == (short["robot_pairs"],
                                                     short["collisions_shelf"])
    ev = card["evaluation"]
    assert ev["policy"]["tasks_per_robot_hour"] >= 0.9 * ev["scripted"]["tasks_per_robot_hour"]


def test_compare_counts_both_controllers():
    pol = FleetPolicy.load(SHIPPED)
    sc, po = compare(pol, [7], robots=2, minutes=0.1, progress=False)
    assert (sc.controller, po.controller) == ("scripted", "policy")
    assert sc.episodes == po.episodes == 1
    assert sc.robot_hours == pytest.approx(2 * 6.0 / 3600.0)
    table = comparison_table([sc, po])
    assert table.count("\n") == 3 and "| policy | 1 |" in table


def test_cli_fleet_policy(tmp_path, capsys):
    from mlb_nav_env.cli import main

    with pytest.raises(SystemExit) as ex:
        main(["fleet", "--policy", str(tmp_path / "nope.zip"), "--no-gif"])
    assert ex.value.code == 2
    assert "no fleet policy file" in capsys.readouterr().err
    assert main(["fleet", "--policy", str(SHIPPED), "--robots", "3", "--minutes", "0.1",
                 "--episodes", "2", "--seed", "5"]) == 0
    out = capsys.readouterr().out
    assert "| scripted | 2 |" in out and "| policy | 2 |" in out
    assert main(["fleet", "--policy", str(SHIPPED), "--robots", "3", "--minutes", "0.1",
                 "--no-gif", "--out", str(tmp_path)]) == 0
    assert "seed 0 policy" in capsys.readouterr().out


@pytest.mark.parametrize("turn", [0.6, -0.35])
def test_the_shield_keeps_every_robot_within_the_tracking_tolerance(turn):
    # A network that drives at full speed while it turns one way: on its own it leaves
    # the released polylines by more than the coordinator's tolerance (what the
    # dependency graph's safety needs); behind the shield no robot ever does, and the
    # fleet still gets on with its tasks.
    def run(track):
        env = fleet.parallel_env(robots=6, coordination="mapf", time_limit=60.0)
        env.reset(seed=3)
        w = env.unwrapped.world
        tol = env.unwrapped.coordinator.tolerance
        pol = FleetPolicy(new_model({"robots": 6}), shield=True, track=track)
        pol.predict = lambda obs: np.tile([1.0, turn], (len(obs), 1))  # type: ignore[method-assign]
        worst = 0.0
        moved = np.zeros(6)
        while env.agents:
            before = w.state[:, :2].copy()
            env.step_array(pol.array(env))
            moved += np.hypot(*(w.state[:, :2] - before).T)
            worst = max(worst, float(np.abs(w.state[:, 7]).max()))
        return worst, tol, moved, env.unwrapped

    worst, tol, _, _ = run(track=False)
    assert worst > tol + 0.05  # the test's network does leave the polylines
    worst, tol, moved, env = run(track=True)
    assert worst <= tol + 1e-9
    # Every robot drove, mostly on the scripted fallback (the scripted controller alone
    # drives these robots 22-44 m in this minute).
    assert (moved > 2.0).all()
    assert env.robot_pairs == 0 and int(env.counts["collisions_shelf"].sum()) == 0


def test_the_shield_stops_a_robot_before_the_end_of_its_path():
    # A network that always asks for full speed, straight on, behind FleetPolicy's shield:
    # the robot comes to rest before the end of its path, however fast it arrives.
    env = fleet.parallel_env(robots=1, coordination="none", time_limit=30.0)
    env.reset(seed=0)
    w = env.unwrapped.world
    x, y, th = w.state[0, :3]
    for length in (0.3, 1.0, 3.0):
        w.set_path(0, np.array([[x, y], [x + length * np.cos(th), y + length * np.sin(th)]]))
        end = w.arc[w.off[0, 1] - 1]
        pol = FleetPolicy(new_model({"robots": 1}), shield=True)
        pol.predict = lambda obs: np.tile([1.0, 0.0], (len(obs), 1))  # type: ignore[method-assign]
        travelled = []
        for _ in range(200):
            w.step(pol.array(env))
            travelled.append(w.state[0, 3])  # speed
            assert w.state[0, 5] <= end + 1e-9  # progress along the path never passes its end
        assert abs(travelled[-1]) < 1e-9 and max(travelled) > 0.1
        x, y, th = w.state[0, :3]
