"""The env with coordination='mapf' and the scripted controller: the coordinator's
contract seen from the env (robots on their released polylines, no contact, tasks done)."""

from __future__ import annotations

import numpy as np
import pytest

from mlb_nav_env import fleet


def _distance_to_polyline(x, p):
    if len(p) < 2:
        return float(np.hypot(*(x - p[0])))
    a, b = p[:-1], p[1:]
    e = b - a
    l2 = np.maximum((e ** 2).sum(1), 1e-12)
    t = np.clip(((x - a) * e).sum(1) / l2, 0.0, 1.0)
    return float(np.hypot(*(a + t[:, None] * e - x).T).min())


def test_mapf_fleet_keeps_to_released_paths_without_contacts():
    env = fleet.parallel_env(robots=8, coordination="mapf", time_limit=120.0)
    env.reset(seed=4)
    ctrl = fleet.FleetController(env)
    w = env.world
    tol = env.coordinator.tolerance
    worst = 0.0
    infos = {}
    while env.agents:
        _, _, _, _, infos = env.step(ctrl.actions())
        for i in range(8):
            worst = max(worst, _distance_to_polyline(w.positions[i], w.path(i)))
    assert worst <= tol + 1e-9
    assert sum(i["collisions_robot"] + i["collisions_shelf"] for i in infos.values()) == 0
    assert sum(i["tasks_done"] for i in infos.values()) >= 4
    assert env.stats.deadlocks == 0
    # Spawns and spots are on distinct coarse cells.
    spots = env.stream.spots
    cells = [env.coordinator.cell_of(p) for p in np.vstack([spots.picks, spots.drops])]
    assert None not in cells and len(set(cells)) == len(cells)


def test_a_robot_delivers_to_the_free_slot_of_its_station():
    from mlb_nav_env.fleet.env import DROPPING, TO_DROP

    env = fleet.parallel_env(robots=3, coordination="mapf", drop_slots=3)
    env.reset(seed=0)
    spots = env.stream.spots
    k = int(np.flatnonzero(np.bincount(spots.drop_groups) == 3)[0])
    slots = np.flatnonzero(spots.drop_groups == k)
    task = env.stream.next()
    task = type(task)(task.id, task.pick, spots.drops[slots[0]].copy(), task.pick_index,
                      int(slots[0]))
    w = env.world
    assert np.array_equal(env._drop_slot(0, task), spots.drops[slots[0]])  # all free
    w.phase[1], env.targets[1] = DROPPING, spots.drops[slots[0]]
    got = env._drop_slot(0, task)  # its own slot is held: the nearest free one
    free = spots.drops[slots[1:]]
    d = np.hypot(*(free - w.positions[0]).T)
    assert np.array_equal(got, free[np.argmin(d)])
    w.phase[2], env.targets[2] = TO_DROP, got
    assert np.array_equal(env._drop_slot(0, task), free[np.argmax(d)])
    w.phase[0], env.targets[0] = TO_DROP, spots.drops[slots[0]]
    assert np.array_equal(env._drop_slot(0, task), free[np.argmax(d)])  # not itself


@pytest.mark.slow
def test_forty_robots_seed_1001_no_deadlock():
    # The deadlock of the last benchmark: thesis, N = 40, seed 1001, 10 minutes. Robots
    # waited beside drop slots other robots held (while the station's other slots were
    # free) in the bottom aisle; the queue behind them reached a robot
    # 15 m away, which stood 30 s with nothing planned.
    from mlb_nav_env.fleet.episodes import run_fleet_episode

    env = fleet.parallel_env(robots=40, coordination="mapf")
    e = run_fleet_episode(env, 1001)
    assert e.deadlocks == 0 and e.robot_pairs == 0 and e.collisions_shelf == 0
    assert e.tasks >= 100


@pytest.mark.slow
@pytest.mark.parametrize(("robots", "seed"), [(10, 1013), (40, 1009)])
def test_no_robot_waits_30_s(robots, seed):
    # Deadlock events of the last benchmarks, each one robot that waited 30 s: N = 10,
    # seed 1013 (for a robot that PIBT moved back and forth 16 steps ahead of it; fixed
    # by replanning from the released ends) and N = 40, seed 1009 (to enter the busy
    # aisle before a drop slot; fixed by putting the longest waiting first).
    from mlb_nav_env.fleet.episodes import run_fleet_episode

    env = fleet.parallel_env(robots=robots, coordination="mapf")
    e = run_fleet_episode(env, seed)
    assert e.deadlocks == 0 and e.robot_pairs == 0 and e.collisions_shelf == 0
    assert e.tasks >= 3 * robots


@pytest.mark.slow
def test_twenty_robots_seed_1002_no_deadlock():
    # The last benchmark's one deadlock without people: N = 20, seed 1002. A robot at a
    # drop slot waited 21 s for a robot 10 m away whose released path, 16 cells long,
    # crossed the cell in front of it (then 30 s in all). A robot now holds at most 4
    # released cells beyond its own (MAPFOptions.release).
    from mlb_nav_env.fleet.episodes import run_fleet_episode

    env = fleet.parallel_env(robots=20, coordination="mapf")
    e = run_fleet_episode(env, 1002)
    assert e.deadlocks == 0 and e.robot_pairs == 0 and e.collisions_shelf == 0
    assert e.tasks >= 110  # 105 before


@pytest.mark.slow
@pytest.mark.parametrize(("seed", "before"), [(1013, 24), (1015, 7), (1001, 49)])
def test_ten_robots_among_people_no_deadlock(seed, before):
    # N = 10 with 10 people and forklifts (the last benchmark: 68 deadlock events in 20
    # episodes, 35 of them on seed 1013). Seed 1013: a robot stood 9 minutes beside a
    # stopped forklift, whose side was in the corridor of the robot's heading while its
    # path passed 0.1 m clear; the forklift, with the robot within reach of its corners,
    # could not turn away (the controller now checks its way along its path against
    # agents standing still). Seed 1015: a robot within reach of a stopped forklift was
    # planned out of the closed cells around it through the forklift's side (cells
    # under an agent's body are now blocked), or sent back towards it between two cells.
    # Seed 1001: the path check's margin grown by the robot's 0.1 m cross-track error
    # stopped it beside a forklift's corner its path passed 0.1 m clear.
    from mlb_nav_env.fleet.episodes import run_fleet_episode

    env = fleet.parallel_env(robots=10, coordination="mapf", dynamic_obstacles=10)
    e = run_fleet_episode(env, seed)
    assert e.deadlocks == 0 and e.robot_pairs == 0 and e.collisions_shelf == 0
    assert e.collisions_agent == 0
    assert e.tasks >= min(before, 40)
    assert env.coordinator.stats["off_track_ticks"] == 0
