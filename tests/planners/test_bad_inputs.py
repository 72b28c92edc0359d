"""Bad inputs each get their own error, with a message that says what is wrong."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

import planners
from planners import (
    Costmap,
    CostmapError,
    CostModel,
    InvalidCellError,
    LandmarkError,
    Landmarks,
    NoPathError,
    PlanningError,
    ThesisInflation,
)

ALL = list(planners.PLANNERS)


@pytest.fixture(scope="module")
def special() -> Costmap:
    """6 x 8 free grid with a lethal, an inscribed, an unknown and a graded cell."""
    costs = np.zeros((6, 8), dtype=np.uint8)
    costs[1, 1] = 254
    costs[2, 2] = 253
    costs[3, 3] = 255
    costs[4, 4] = 100
    return Costmap(costs)


@pytest.fixture(scope="module")
def split() -> Costmap:
    """A wall across column 4 splits the map into two regions."""
    occ = np.zeros((6, 9), dtype=bool)
    occ[:, 4] = True
    return Costmap.from_occupancy(occ, inflation=ThesisInflation(radius=0))


def test_error_hierarchy():
    for e in (CostmapError, InvalidCellError, LandmarkError, NoPathError):
        assert issubclass(e, PlanningError)


@pytest.mark.parametrize("planner", ALL)
@pytest.mark.parametrize("cell", [(-1, 0), (0, -1), (6, 0), (0, 8), (100, 100)])
@pytest.mark.parametrize("which", ["start", "goal"])
def test_out_of_bounds(special, planner, cell, which):
    s, g = (cell, (0, 0)) if which == "start" else ((0, 0), cell)
    with pytest.raises(InvalidCellError) as e:
        planners.plan(special, s, g, planner)
    msg = str(e.value)
    assert which in msg and f"({cell[0]}, {cell[1]})" in msg and "6 x 8" in msg, msg


@pytest.mark.parametrize("planner", ALL)
@pytest.mark.parametrize("cell,cost", [((1, 1), 254), ((2, 2), 253), ((3, 3), 255)])
@pytest.mark.parametrize("which", ["start", "goal"])
def test_impassable_cells(special, planner, cell, cost, which):
    s, g = (cell, (0, 7)) if which == "start" else ((0, 7), cell)
    with pytest.raises(InvalidCellError) as e:
        planners.plan(special, s, g, planner)
    msg = str(e.value)
    assert which in msg and f"({cell[0]}, {cell[1]})" in msg and str(cost) in msg, msg


def test_unknown_cell_allowed_when_the_model_says_so(special):
    model = CostModel.thesis(allow_unknown=True)
    for planner in ALL:
        r = planners.plan(special, (3, 3), (0, 7), planner, cost_model=model)
        assert r.path[0].tolist() == [3, 3]


@pytest.mark.parametrize("planner", ALL)
@pytest.mark.parametrize("bad", [(1.5, 2), (1, 2.25), (math.nan, 1), (math.inf, 1), ("1", "2"),
                                 (True, False), (1, 2, 3), (1,), 5, None, [[1, 2]]])
def test_non_integer_or_malformed_cells(special, planner, bad):
    with pytest.raises(InvalidCellError, match="start"):
        planners.plan(special, bad, (0, 0), planner)


def test_integral_floats_are_cells(special):
    a = planners.plan(special, (0.0, 0.0), (5.0, 7.0), "astar")
    b = planners.plan(special, np.array([0, 0], np.int32), (5, 7), "astar")
    assert a.cost == b.cost and a.path[0].tolist() == [0, 0]


@pytest.mark.parametrize("planner", ALL)
def test_unreachable_goal(split, planner):
    with pytest.raises(NoPathError) as e:
        planners.plan(split, (2, 1), (3, 7), planner)
    msg = str(e.value)
    assert "(3, 7)" in msg and "(2, 1)" in msg, msg


def test_unreachable_goal_corner_rule():
    # a diagonal gap: passable only with corner cutting
    occ = np.ones((4, 4), dtype=bool)
    occ[1, 1] = occ[2, 2] = False
    cm = Costmap.from_occupancy(occ, inflation=ThesisInflation(radius=0))
    for planner in ALL:
        with pytest.raises(NoPathError):
            planners.plan(cm, (1, 1), (2, 2), planner, cost_model="uniform")
        r = planners.plan(cm, (1, 1), (2, 2), planner,
                          cost_model=CostModel.uniform(corner_cutting=True))
        assert r.cost == pytest.approx(math.sqrt(2))


@pytest.mark.parametrize(
    "costs,what",
    [
        (np.zeros((4, 4), dtype=np.float64), "uint8"),
        (np.zeros((4, 4), dtype=np.int64), "uint8"),
        (np.zeros((4, 4), dtype=bool), "uint8"),
        (np.zeros((4, 4, 1), dtype=np.uint8), "2-D"),
        (np.zeros(16, dtype=np.uint8), "2-D"),
        (np.zeros((0, 4), dtype=np.uint8), "non-empty"),
        (np.zeros((4, 0), dtype=np.uint8), "non-empty"),
        (np.zeros((0, 0), dtype=np.uint8), "non-empty"),
        ([[0, 0], [0, 0]], "numpy array"),
    ],
)
def test_bad_costmaps(costs, what):
    with pytest.raises(CostmapError, match=re.escape(what)):
        Costmap(costs)


@pytest.mark.parametrize("planner", ALL)
def test_plan_rejects_bad_costmaps(planner):
    with pytest.raises(CostmapError, match="uint8"):
        planners.plan(np.zeros((4, 4)), (0, 0), (1, 1), planner)
    with pytest.raises(CostmapError):
        planners.plan([[0, 0]], (0, 0), (0, 1), planner)


def test_plan_accepts_a_raw_uint8_array():
    r = planners.plan(np.zeros((4, 4), np.uint8), (0, 0), (3, 3), "dijkstra", cost_model="uniform")
    assert r.cost == pytest.approx(3 * math.sqrt(2))


@pytest.mark.parametrize("resolution", [0, -0.05, math.nan, math.inf])
def test_bad_resolution(resolution):
    with pytest.raises(CostmapError, match="resolution"):
        Costmap(np.zeros((2, 2), np.uint8), resolution=resolution)


@pytest.mark.parametrize("origin", [(math.nan, 0), (0, math.inf), (1,), "xy", None])
def test_bad_origin(origin):
    with pytest.raises(CostmapError, match="origin"):
        Costmap(np.zeros((2, 2), np.uint8), origin=origin)


@pytest.mark.parametrize("occ", [np.zeros((3, 3)), np.full((3, 3), 2), np.zeros((0, 3), bool),
                                 np.zeros(3, bool)])
def test_bad_occupancy(occ):
    with pytest.raises(CostmapError, match="occupancy"):
        Costmap.from_occupancy(occ)


def test_bad_unknown_mask():
    with pytest.raises(CostmapError, match="shape"):
        Costmap.from_occupancy(np.zeros((3, 3), bool), unknown=np.zeros((3, 4), bool))


@pytest.mark.parametrize("radius", [-1, 2.5, True, "5"])
def test_bad_inflation_radius(radius):
    with pytest.raises(CostmapError, match="radius"):
        ThesisInflation(radius=radius)


@pytest.mark.parametrize("field", ["inscribed_radius", "inflation_radius", "cost_scaling_factor"])
@pytest.mark.parametrize("value", [-0.1, math.nan, math.inf])
def test_bad_nav2_inflation(field, value):
    with pytest.raises(CostmapError, match=field):
        planners.Nav2Inflation(**{field: value})


def test_bad_inflation_type():
    with pytest.raises(CostmapError, match="inflation"):
        Costmap.from_occupancy(np.zeros((3, 3), bool), inflation=5)


@pytest.mark.parametrize("name", ["alpha", "beta"])
@pytest.mark.parametrize("value", [-1e-9, -1.0, math.nan, math.inf, -math.inf, "1", None, True])
def test_bad_alpha_beta(name, value):
    with pytest.raises(CostmapError, match=name) as e:
        CostModel(**{name: value})
    assert repr(value) in str(e.value) or str(value) in str(e.value)


@pytest.mark.parametrize("unknown_cost", [-1, 253, 255])
def test_bad_unknown_cost(unknown_cost):
    with pytest.raises(CostmapError, match="unknown_cost"):
        CostModel(unknown_cost=unknown_cost)


def test_bad_preset(special):
    with pytest.raises(CostmapError, match="nav2"):
        CostModel.preset("nav2")
    with pytest.raises(CostmapError, match="nav2"):
        planners.plan(special, (0, 0), (5, 7), cost_model="nav2")
    with pytest.raises(CostmapError, match="CostModel"):
        planners.plan(special, (0, 0), (5, 7), cost_model=3)


def test_unknown_planner_name(special):
    with pytest.raises(ValueError, match="'a_star'") as e:
        planners.plan(special, (0, 0), (5, 7), "a_star")
    for name in ALL:
        assert name in str(e.value)


@pytest.mark.parametrize("planner", ["astar", "bidirectional_astar", "mlb_astar"])
@pytest.mark.parametrize("w", [0.999, 0.0, -2.0, math.nan, math.inf, "2", None, True])
def test_bad_heuristic_weight(special, planner, w):
    with pytest.raises(ValueError, match="heuristic_weight"):
        planners.plan(special, (0, 0), (5, 7), planner, heuristic_weight=w)


def test_bad_variant(special):
    with pytest.raises(ValueError, match="variant"):
        planners.mlb_astar(special, (0, 0), (5, 7), variant="fast")
    with pytest.raises(ValueError, match="heuristic_weight"):
        planners.mlb_astar(special, (0, 0), (5, 7), variant="thesis", heuristic_weight=2)


@pytest.mark.parametrize("threshold", [-1.0, math.nan, math.inf, "0"])
def test_bad_smoothing_threshold(special, threshold):
    with pytest.raises(ValueError, match="smoothing_threshold"):
        planners.plan(special, (0, 0), (5, 7), "astar", smoothing_threshold=threshold)


def test_bad_frame(special):
    with pytest.raises(InvalidCellError, match="frame"):
        planners.plan(special, (0, 0), (5, 7), "astar", frame="pixels")


def test_dijkstra_options_are_keyword_only(special):
    with pytest.raises(TypeError):
        planners.dijkstra(special, (0, 0), (5, 7), "uniform")


def test_bad_landmark_strategy(special):
    with pytest.raises(LandmarkError, match="'random'"):
        Landmarks.build(special, strategy="random")


@pytest.mark.parametrize("count", [0, -3, 2.5, True])
def test_bad_landmark_count(special, count):
    with pytest.raises(LandmarkError, match="count"):
        Landmarks.build(special, count=count)


@pytest.mark.parametrize("cells", [[(1, 1)], [(0, 0), (2, 2)], [(6, 0)], [(-1, 0)]])
def test_landmark_cells_must_be_passable_and_inside(special, cells):
    bad = next(c for c in cells if c != (0, 0))
    with pytest.raises(LandmarkError, match=re.escape(f"({bad[0]}, {bad[1]})")):
        Landmarks.build(special, cells=cells)


@pytest.mark.parametrize("cells", [np.zeros((0, 2), np.int64), np.zeros((2, 3), np.int64),
                                   np.array([[0.5, 1.0]]), np.array([1, 2])])
def test_landmark_cells_shape(special, cells):
    with pytest.raises(LandmarkError, match="cells"):
        Landmarks.build(special, cells=cells)


def test_landmarks_need_a_passable_cell():
    with pytest.raises(LandmarkError, match="passable"):
        Landmarks.build(Costmap(np.full((3, 3), 254, np.uint8)))


def test_landmarks_for_another_costmap(special):
    lm = Landmarks.build(special, count=4)
    other_shape = Costmap(np.zeros((6, 9), np.uint8))
    with pytest.raises(LandmarkError, match="grid"):
        planners.mlb_astar(other_shape, (0, 0), (5, 7), landmarks=lm)
    costs = special.costs.copy()
    costs[5, 0] = 7
    other_costs = Costmap(costs)
    with pytest.raises(LandmarkError, match="costs"):
        planners.mlb_astar(other_costs, (0, 0), (5, 7), landmarks=lm)
    # an equal costmap (another object, same costs) is fine
    same = Costmap(special.costs.copy(), resolution=0.1)
    assert planners.mlb_astar(same, (0, 0), (5, 7), landmarks=lm).cost == pytest.approx(
        planners.dijkstra(special, (0, 0), (5, 7)).cost, rel=1e-9)


@pytest.mark.parametrize("model", [CostModel.uniform(), CostModel.thesis(corner_cutting=True),
                                   CostModel.thesis(allow_unknown=True), CostModel(alpha=0.04,
                                                                                  beta=4.0)])
def test_landmarks_for_another_model(special, model):
    lm = Landmarks.build(special, CostModel.thesis(), count=4)
    with pytest.raises(LandmarkError, match="built for"):
        planners.mlb_astar(special, (0, 0), (5, 7), cost_model=model, landmarks=lm)


def test_landmarks_wrong_type(special):
    with pytest.raises(TypeError, match="Landmarks"):
        planners.mlb_astar(special, (0, 0), (5, 7), landmarks=np.zeros((48, 2)))
    with pytest.raises(CostmapError, match="Costmap"):
        Landmarks.build(special.costs)
