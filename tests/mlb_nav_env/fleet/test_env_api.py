"""The fleet env against PettingZoo's own checkers, seeding, episodes and bad input."""

from __future__ import annotations

import numpy as np
import pytest
from pettingzoo.test import parallel_api_test, parallel_seed_test

from mlb_nav_env import fleet


def test_parallel_api(make_fleet):
    parallel_api_test(make_fleet(robots=3, time_limit=15.0), num_cycles=200)


def test_parallel_api_reactive_with_people(make_fleet):
    parallel_api_test(make_fleet(robots=2, coordination="reactive", dynamic_obstacles=3,
                                 time_limit=5.0), num_cycles=60)


def test_parallel_seed(make_fleet):
    parallel_seed_test(lambda: make_fleet(robots=3, time_limit=10.0), num_cycles=60)


def test_aec_api():
    from pettingzoo.test import api_test

    api_test(fleet.env(robots=2, time_limit=3.0), num_cycles=40)


def _episode(env, seed, steps):
    _obs, _ = env.reset(seed=seed)
    ctrl = fleet.FleetController(env)
    trace = [env.world.positions.copy()]
    tasks = [(t.id, tuple(t.pick), tuple(t.drop)) for t in env.open]
    for _ in range(steps):
        _, _rew, _, _, infos = env.step(ctrl.actions())
        trace.append(env.world.positions.copy())
    return np.array(trace), tasks, infos


def test_same_seed_same_task_stream_and_episode(make_fleet):
    a = make_fleet(robots=4)
    b = make_fleet(robots=4)
    ta, qa, ia = _episode(a, 7, 150)
    tb, qb, ib = _episode(b, 7, 150)
    assert qa == qb
    assert np.array_equal(ta, tb)
    assert ia == ib
    tc, qc, _ = _episode(a, 8, 10)
    assert qc != qa and not np.array_equal(tc[0], ta[0])
    # The stream alone is a function of its seed.
    s1 = fleet.TaskStream(a.stream.spots, seed=3)
    s2 = fleet.TaskStream(a.stream.spots, seed=3)
    assert [(s1.next().pick_index, s1.next().drop_index) for _ in range(20)] == [
        (s2.next().pick_index, s2.next().drop_index) for _ in range(20)]


def test_robots_complete_tasks_and_truncate(make_fleet):
    env = make_fleet(robots=3, time_limit=90.0)
    _, _, infos = _episode(env, 0, env.config.steps)
    assert env.agents == []
    done = sum(i["tasks_done"] for i in infos.values())
    assert done >= 1
    for i in infos.values():
        assert {"reward_progress", "reward_task", "reward_collision", "reward_time",
                "tasks_done", "picks_done", "collisions_robot", "collisions_shelf"} <= set(i)
    with pytest.raises(RuntimeError, match="reset"):
        env.step({a: np.zeros(2) for a in env.possible_agents})


def test_observation_has_neighbours_phase_and_hold(make_fleet):
    env = make_fleet(robots=3, neighbours=2)
    obs, infos = env.reset(seed=0)
    w = env.world
    base = w.base_layout.size
    o = obs["robot_0"]
    assert o.shape == env.observation_space("robot_0").shape
    assert o[base] == 1.0 and o[base + 5] == 1.0  # two neighbours present
    # The nearest neighbour's relative position (robot frame) matches the states.
    p = w.positions
    d = np.hypot(*(p[1:] - p[0]).T)
    j = 1 + int(np.argmin(d))
    th = w.headings[0]
    rel = p[j] - p[0]
    x = (np.cos(th) * rel[0] + np.sin(th) * rel[1]) / env.config.neighbour_range
    y = (-np.sin(th) * rel[0] + np.cos(th) * rel[1]) / env.config.neighbour_range
    n = max(1.0, np.hypot(x, y))
    assert o[base + 1:base + 3] == pytest.approx([x / n, y / n], abs=1e-5)
    phase = o[base + 10:base + 10 + len(fleet.PHASES)]
    assert phase.sum() == 1.0 and fleet.PHASES[int(np.argmax(phase))] == infos["robot_0"]["phase"]


def test_lidar_sees_other_robots(make_fleet):
    env = make_fleet(robots=2)
    env.reset(seed=0)
    w = env.world
    w.state[1, 0:2] = w.state[0, 0:2] + 1.5 * np.array([np.cos(w.headings[0]),
                                                         np.sin(w.headings[0])])
    w.observe()
    # Ray 0 looks straight ahead: the other disc's near edge is 1.5 - r away.
    free = w.ranges[0, 0]
    assert free <= 1.5 - env.config.env.robot_radius + 1e-9


@pytest.mark.parametrize("kwargs, match", [
    ({"robots": 0}, "robots"),
    ({"coordination": "psychic"}, "coordination"),
    ({"assignment": "random"}, "assignment"),
    ({"time_limit": -1.0}, "time_limit"),
    ({"pallets": 2}, "pallets"),
    ({"max_sped": 2.0}, "unknown argument"),
])
def test_bad_arguments(kwargs, match):
    with pytest.raises((ValueError, TypeError), match=match):
        fleet.parallel_env(**kwargs)


def test_bad_actions(make_fleet):
    env = make_fleet(robots=2)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="no action"):
        env.step({"robot_0": np.zeros(2)})
    with pytest.raises(ValueError, match="shape"):
        env.step({"robot_0": np.zeros(3), "robot_1": np.zeros(2)})
    with pytest.raises(ValueError, match="finite"):
        env.step({"robot_0": np.array([np.nan, 0.0]), "robot_1": np.zeros(2)})


def test_chargers_drain_and_charge(make_fleet):
    env = make_fleet(robots=1, chargers=True, battery_drain=1 / 20.0, battery_low=0.5,
                     charge_rate=0.5, time_limit=150.0)
    _, _, infos = _episode(env, 1, env.config.steps)
    assert sum(i["charges"] for i in infos.values()) >= 1
    spots = env.stream.spots
    assert len(spots.chargers) == 4


def test_hungarian_assignment_runs(make_fleet):
    env = make_fleet(robots=4, assignment="hungarian")
    _, infos = env.reset(seed=2)
    assert all(i["phase"] == "to_pick" for i in infos.values())
    assert len({i["task"] for i in infos.values()}) == 4
