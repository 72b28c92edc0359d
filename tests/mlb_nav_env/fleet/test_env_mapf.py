"""The env with coordination='mapf' and the scripted controller: the coordinator's
contract seen from the env (robots on their released polylines, no contact, tasks done)."""

from __future__ import annotations

import numpy as np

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
