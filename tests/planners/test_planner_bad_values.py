"""Smaller hostile inputs to the planners (issue 13)."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import planners
from planners import Costmap, CostmapError, InvalidCellError


@pytest.fixture(scope="module")
def cm() -> Costmap:
    occ = np.zeros((30, 40), bool)
    occ[5:25, 20] = True
    return Costmap.from_occupancy(occ)


@pytest.mark.parametrize("planner", ["mlb_astar", "astar", "bidirectional_astar"])
def test_heuristic_weight_has_an_upper_bound(cm: Costmap, planner: str) -> None:
    for w in (1e308, 1e7, np.float64(1e300)):
        with pytest.raises(ValueError, match=r"heuristic_weight must lie in \[1, 1e\+06\]"):
            planners.plan(cm, (1, 1), (28, 38), planner, heuristic_weight=w)
    # the bound itself still finds the reachable goal
    r = planners.plan(cm, (1, 1), (28, 38), planner, heuristic_weight=1e6)
    assert r.path[-1].tolist() == [28, 38]


@pytest.mark.parametrize("res", [0, 0.0, -1, float("nan"), float("inf"), "0.05", True])
def test_zero_resolution_with_obstacles_is_a_costmap_error(res: object) -> None:
    occ = np.zeros((10, 10), bool)
    occ[5, 5] = True
    with pytest.raises(CostmapError, match="resolution must be a finite number > 0"):
        Costmap.from_occupancy(occ, resolution=res, inflation=planners.ThesisInflation(3))


@pytest.mark.parametrize("bad", [(5 + 0j, 5), np.array([5 + 0j, 5]), ("5", "5"),
                                 np.array(["5", "5"]), np.array([True, False])])
def test_complex_and_text_cells_are_refused(cm: Costmap, bad: object) -> None:
    with pytest.raises(InvalidCellError, match=r"real numbers|pair of numbers"):
        planners.plan(cm, bad, (28, 38))
    with pytest.raises(InvalidCellError):
        planners.plan(cm, (1, 1), bad)


def test_an_unpickled_result_is_read_only(cm: Costmap) -> None:
    r = planners.plan(cm, (1, 1), (28, 38))
    back = pickle.loads(pickle.dumps(r))
    assert np.array_equal(back.path, r.path) and back.cost == r.cost
    for a in (back.path, back.waypoints):
        assert not a.flags.writeable
        with pytest.raises(ValueError, match="read-only"):
            a[0, 0] = 99
