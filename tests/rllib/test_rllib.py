"""RLlib (issue 17): one PPO iteration of examples/train_rllib.py on a local Ray with the
plain id ``MLBWarehouse-v0`` sampled by an env runner process, ``is_success`` logged; one
multi-agent iteration on the fleet (``ParallelPettingZooEnv``, one shared policy), and
the fleet's metrics checked against its own counters.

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


FLEET = {"robots": 3, "coordination": "none", "time_limit": 90.0, "layout": "thesis"}


def test_one_multi_agent_iteration_on_the_fleet_with_one_shared_policy(tmp_path,
                                                                        monkeypatch):
    monkeypatch.setenv("RAY_AUTH_MODE", "disabled")
    example = runpy.run_path(str(ROOT / "examples" / "train_rllib.py"))
    out = tmp_path / "fleet.json"
    # 2 robots, 30 s episodes (300 env steps): a batch of 600 env steps ends two episodes
    assert example["main"](["--fleet", "--robots", "2", "--minutes", "0.5",
                            "--iterations", "1", "--num-env-runners", "1",
                            "--train-batch-size", "600", "--minibatch-size", "100",
                            "--epochs", "1", "--net", "16", "--num-cpus", "2",
                            "--json", str(out)]) == 0
    (row,) = json.loads(out.read_text())["iterations"]
    steps = row["env_steps"]
    assert steps >= 600
    # multi-agent: every robot is an agent stepping with the env ...
    assert row["agent_steps"] == {"robot_0": steps, "robot_1": steps}
    assert row["robot_steps"] == 2 * steps
    # ... and all of them feed one policy, the only module the learner trains
    assert row["module_steps"] == {"shared": 2 * steps}
    assert row["modules"] == ["shared"]
    # the fleet's metrics of the finished episodes are there (counts per episode)
    for name in ("tasks", "picks", "robot_contacts", "shelf_contacts", "agent_contacts"):
        assert row[name] is not None and row[name] >= 0.0
    assert row["return_per_robot"] == pytest.approx(row["episode_return_mean"] / 2)


def test_the_fleet_metrics_are_the_fleets_own_counts_through_the_rllib_wrapper():
    from ray.rllib.env.multi_agent_env import MultiAgentEnv

    from mlb_nav_env import fleet
    from mlb_nav_env.fleet.episodes import run_fleet_episode
    from mlb_nav_env.rllib import fleet_episode_metrics, make_fleet_env

    env = make_fleet_env(FLEET)
    assert isinstance(env, MultiAgentEnv)
    assert set(env.observation_space.spaces) == {"robot_0", "robot_1", "robot_2"}
    obs, _ = env.reset(seed=1000)
    ctrl = fleet.FleetController(env.get_sub_environments)
    while True:
        obs, _, term, trunc, infos = env.step(ctrl.actions())
        if trunc["__all__"] or term["__all__"]:
            break
    assert env.observation_space.contains(obs)
    got = fleet_episode_metrics(infos)
    # the same episode on the bare PettingZoo env, by the scripted episode runner (the
    # same float32 action dicts through step())
    bare = fleet.parallel_env(**FLEET)
    ref = run_fleet_episode(bare, 1000, controller=fleet.FleetController(bare).actions)
    assert got["tasks"] == ref.tasks > 0
    assert got["shelf_contacts"] == ref.collisions_shelf
    assert got["robot_contacts"] == ref.collisions_robot
    assert got["agent_contacts"] == ref.collisions_agent == 0
    with pytest.raises(ValueError, match="tasks_done"):
        fleet_episode_metrics({"robot_0": {"phase": "idle"}})
