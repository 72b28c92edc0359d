"""The replanner's goal field (MLB A* on a map that only rises, as a LocalCostmap with the
inscribed band keeps it): every plan to a goal after the first searches with the bound the
first plan's backward search left, while no cell has opened that was impassable then.
Each plan's cost is checked against scipy's Dijkstra on the map as it is then, while
obstacles come and go, marks expire and the start moves; the first goal's field is made
on the known map (as a navigator's first plan), the second's on a map with marks, which
open again (the field is made anew)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from reference import Reference

import planners
from planners import LocalCostmap

INFL = planners.ThesisInflation(radius=4, inscribed_radius=0.25)


def _map(seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    occ = np.zeros((44, 64), bool)
    occ[[0, -1], :] = occ[:, [0, -1]] = True
    for _ in range(6):  # shelves
        r, c = rng.integers([3, 3], [38, 50])
        occ[r : r + 3, c : c + int(rng.integers(5, 14))] = True
    return occ


@pytest.mark.parametrize("seed", range(6))
def test_plans_with_the_goal_field_cost_what_dijkstra_finds(seed) -> None:
    rng = np.random.default_rng(100 + seed)
    occ = _map(seed)
    base = planners.Costmap.from_occupancy(occ, resolution=0.1, inflation=INFL)
    lm = planners.default_landmarks(base)
    pallets = rng.integers([2, 2], [42, 62], size=(int(rng.integers(0, 20)), 2))
    known = occ.copy()
    known[pallets[:, 0], pallets[:, 1]] = True  # known beyond the base, never cleared
    lc = LocalCostmap(known, 0.1, (0.0, 0.0), INFL, base=base, landmarks=lm,
                      band="inscribed", margin=0.1)
    lc.persistence = lc.steady_persistence = 0.4  # marks expire: cells open again
    rp = lc.replanner
    angles = np.linspace(-math.pi, math.pi, 12, endpoint=False)
    free = np.argwhere(lc.costs < planners.INSCRIBED)
    goal = tuple(int(v) for v in free[rng.integers(len(free))])
    checked = field_plans = rebuilt = 0
    ref = Reference(lc.costmap, rp.model)
    start = tuple(int(v) for v in free[rng.integers(len(free))])
    want = float(ref.costs_from([start])[0][goal])
    if math.isfinite(want):  # the first plan, on the known map: the field is made
        assert rp.plan(start, goal).cost == pytest.approx(want, rel=1e-9)
    for step in range(60):
        if step == 30:  # a new goal: its field is made on a map with marks that expire
            goal = tuple(int(v) for v in free[rng.integers(len(free))])
        lc.track(rng.integers([2, 2], [42, 62], size=(int(rng.integers(0, 5)), 2)))
        x, y = rng.uniform([0.3, 0.3], [6.1, 4.1])
        lc.observe((float(x), float(y), 0.0), rng.uniform(0.2, 8.0, 12), angles, 4.0,
                   t=0.1 * step)
        lc.flush()
        ok = np.argwhere(lc.costs < planners.INSCRIBED)
        start = tuple(int(v) for v in ok[rng.integers(len(ok))])
        if goal not in {tuple(c) for c in ok.tolist()}:
            continue
        ref = Reference(lc.costmap, rp.model)
        want = float(ref.costs_from([start])[0][goal])
        had_field = (rp._field is not None and rp._field.opened == 0
                     and rp._field.goal == ref.flat(goal))
        rebuilt += rp._field is not None and rp._field.opened > 0
        if not math.isfinite(want):
            with pytest.raises(planners.NoPathError):
                rp.plan(start, goal)
            checked += 1
            continue
        r = rp.plan(start, goal)
        assert r.cost == pytest.approx(want, rel=1e-9), step
        ref.assert_valid_path(r.path, start, goal)
        for theta in (0.0, 30.0):  # the smoothing on the map as it is, read from its tiles
            got = rp.plan(start, goal, smoothing_threshold=theta)
            np.testing.assert_array_equal(
                got.waypoints, planners.smooth_path(lc.costmap, got.path, threshold=theta))
        checked += 1
        field_plans += had_field
    assert checked >= 20 and field_plans >= 3 and rebuilt >= 1
