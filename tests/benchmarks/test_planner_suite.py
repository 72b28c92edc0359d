"""The planner suite's parts run (a small map, few pairs) and the generated maze is a maze."""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from benchmarks.planner_suite import SuiteMap, maze_occupancy, measure, pair_distance, report
from planners import Costmap, CostModel, ThesisInflation


def test_the_maze_is_one_connected_perfect_maze():
    occ = maze_occupancy(rows=4, cols=6, cell=10, wall=2, seed=3)
    assert occ.shape == (4 * 10 + 2, 6 * 10 + 2)
    _, count = ndimage.label(~occ)
    assert count == 1  # every room reachable
    # a perfect maze on 4 x 6 rooms has 23 openings: rooms + openings - 1 cycles = 0
    rooms = 4 * 6
    openings = 0
    for r in range(4):
        for c in range(6):
            if c + 1 < 6 and not occ[r * 10 + 2 + 4, (c + 1) * 10]:
                openings += 1
            if r + 1 < 4 and not occ[(r + 1) * 10, c * 10 + 2 + 4]:
                openings += 1
    assert openings == rooms - 1
    assert not np.array_equal(occ, maze_occupancy(rows=4, cols=6, cell=10, wall=2, seed=4))


def test_measure_and_report_on_a_small_map(movingai_dir):
    from warehouses import read_movingai_map

    occ = read_movingai_map(movingai_dir / "room-32-32-4.map")
    cm = Costmap.from_occupancy(occ, inflation=ThesisInflation(radius=0))
    model = CostModel.uniform()
    sm = SuiteMap("room-32-32-4 [uniform]", cm, model, pair_distance(cm, model, np.inf))
    f = measure(sm, repeats=1, pairs=5)
    # the one-sided search expands every path cell but the goal; a path of cost >= min_cells
    # has more than min_cells / sqrt(2) cells (no move costs more than sqrt(2) here)
    assert len(f.exp_per_cell) == 5 and np.all(f.exp_per_cell >= 1.0 - np.sqrt(2) / sm.min_cells)
    assert f.gap <= 1e-9 and np.all(f.wall >= f.search) and np.all(f.speedup > 0)
    text = report([f])
    assert "room-32-32-4 [uniform]" in text and "exact: cost equals scipy's" in text


def test_measure_with_given_landmarks_uses_them(movingai_dir):
    import planners
    from benchmarks.planner_suite import random_pairs
    from benchmarks.planners import main_region
    from planners import Landmarks
    from warehouses import read_movingai_map

    occ = read_movingai_map(movingai_dir / "room-32-32-4.map")
    cm = Costmap.from_occupancy(occ, inflation=ThesisInflation(radius=0))
    model = CostModel.uniform()
    sm = SuiteMap("room-32-32-4 [uniform]", cm, model, pair_distance(cm, model, np.inf))
    f = measure(sm, repeats=1, pairs=5, landmarks=("farthest", 3))
    assert f.landmark_count == 3 and f.gap <= 1e-9
    lm = Landmarks.build(cm, model, count=3, strategy="farthest")
    qs = random_pairs(cm, model, 5, sm.min_cells, seed=0, main=main_region(cm, model))
    want = [planners.mlb_astar(cm, s, g, cost_model=model, landmarks=lm) for s, g in qs]
    np.testing.assert_allclose(f.exp_per_cell, [r.expansions / len(r.path) for r in want])
    assert "3 'farthest' landmarks" in report([f], ("farthest", 3))


def test_stages_option_parses_and_names_the_stages():
    import argparse

    import pytest

    from benchmarks.planners import _stages_spec

    assert _stages_spec("nba:5,uni") == (("nba", 5), ("uni", None))
    assert _stages_spec("uni") == (("uni", None),)
    for bad in ("dfs", "nba:5", "uni:x,nba", "uni:2,nba:5"):
        with pytest.raises(argparse.ArgumentTypeError, match="got"):
            _stages_spec(bad)
    f = _small_figures()
    assert "stages (('nba', 5), ('uni', None))" in report([f], None, (("nba", 5), ("uni", None)))


def _small_figures():
    from benchmarks.planner_suite import MapFigures

    one = np.ones(3)
    return MapFigures("tiny", 10, one, one, one, one, 0.1, 1.0, 4, 0.0)
