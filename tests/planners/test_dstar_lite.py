"""D* Lite against scipy's Dijkstra after every map change and every move of the start."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from reference import Reference

import planners
from planners import Costmap, CostModel, DStarLite, NoPathError, ThesisInflation


def oracle_cost(
    costs: np.ndarray, model: CostModel, s: tuple[int, int], t: tuple[int, int]
) -> float:
    """Optimal cost by scipy on the reference graph of the map as it is now."""
    return float(Reference(Costmap(costs), model).costs_from([s])[0][t])


@settings(max_examples=25, deadline=None)
@given(
    seed=st.integers(0, 2**31 - 1),
    size=st.tuples(st.integers(6, 24), st.integers(6, 24)),
    preset=st.sampled_from(["thesis", "uniform"]),
    corner=st.booleans(),
)
def test_costs_match_scipy_after_each_edit_and_move(seed, size, preset, corner) -> None:
    rng = np.random.default_rng(seed)
    occ = rng.random(size) < 0.2
    cm = Costmap.from_occupancy(occ, inflation=ThesisInflation(radius=int(rng.integers(0, 4))))
    model = CostModel.preset(preset, corner_cutting=corner)
    free = np.argwhere(cm.costs < 253)
    if len(free) < 2:
        return
    s, t = (tuple(int(v) for v in free[i]) for i in rng.choice(len(free), 2, replace=False))
    costs = np.array(cm.costs)
    d = DStarLite(cm, s, t, cost_model=model)
    for step in range(8):
        want = oracle_cost(costs, model, s, t)
        if np.isinf(want):
            with pytest.raises(NoPathError):
                d.plan()
        else:
            r = d.plan()
            assert r.cost == pytest.approx(want, rel=1e-9)
            Reference(Costmap(costs), model).assert_valid_path(r.path, s, t)
            if step % 3 == 2 and len(r.path) > 2:
                s = tuple(int(v) for v in r.path[1])  # the robot moves one cell
                d.move_start(s)
                continue
        # Random edit: some cells rise, some fall, some become walls or open up.
        k = int(rng.integers(1, 6))
        cells = free[rng.choice(len(free), k)]
        vals = rng.choice([0, 0, 40, 120, 252, 254], size=k).astype(np.uint8)
        keep = ~(((cells == s).all(1)) | ((cells == t).all(1)))
        cells, vals = cells[keep], vals[keep]
        costs[cells[:, 0], cells[:, 1]] = vals
        d.update_cells(cells, vals)


def test_update_with_whole_costmap_matches_fresh_plan() -> None:
    rng = np.random.default_rng(3)
    occ = np.zeros((60, 80), bool)
    occ[10:50, 40] = True
    cm = Costmap.from_occupancy(occ)
    d = DStarLite(cm, (30, 5), (30, 75))
    first = d.plan()
    assert first.cost == pytest.approx(planners.dijkstra(cm, (30, 5), (30, 75)).cost, rel=1e-9)
    occ2 = occ.copy()
    occ2[0:12, 40] = True  # close the top gap: the way round is only below
    occ2[rng.integers(0, 60, 30), rng.integers(0, 80, 30)] = True
    occ2[30, 5] = occ2[30, 75] = False
    cm2 = Costmap.from_occupancy(occ2)
    d.update(cm2)
    again = d.plan()
    assert again.cost == pytest.approx(planners.dijkstra(cm2, (30, 5), (30, 75)).cost, rel=1e-9)
    assert again.expansions > 0
    assert np.array_equal(d.costmap.costs, cm2.costs)


def test_unreachable_then_reachable_again() -> None:
    occ = np.zeros((20, 20), bool)
    occ[:, 10] = True
    cm = Costmap.from_occupancy(occ, inflation=None)
    d = DStarLite(cm, (5, 2), (5, 17), cost_model="uniform")
    with pytest.raises(NoPathError, match="unreachable"):
        d.plan()
    d.update_cells([(12, 10)], 0)  # open a door
    assert d.plan().cost == pytest.approx(
        planners.dijkstra(
            Costmap(np.array(d.costmap.costs)), (5, 2), (5, 17), cost_model="uniform"
        ).cost
    )


def test_bad_updates_are_refused() -> None:
    cm = Costmap.from_occupancy(np.zeros((10, 10), bool), inflation=None)
    d = DStarLite(cm, (0, 0), (9, 9))
    with pytest.raises(planners.InvalidCellError, match="outside"):
        d.update_cells([(10, 0)], 0)
    with pytest.raises(planners.CostmapError, match=r"0\.\.255"):
        d.update_cells([(1, 1)], 300)
    with pytest.raises(planners.CostmapError, match="shape"):
        d.update(Costmap.from_occupancy(np.zeros((5, 5), bool)))


def test_an_obstacle_on_the_start_or_goal_pauses_the_search_until_it_moves_on() -> None:
    """A person stepping onto the robot's cell (or its goal) is a map change like any
    other: plan() says "no path" while it stands there, and the search goes on after."""
    model = CostModel.uniform()
    cm = Costmap.from_occupancy(np.zeros((12, 16), bool), inflation=None)
    costs = np.array(cm.costs)
    d = DStarLite(cm, (6, 1), (6, 14), cost_model=model)
    assert d.plan().cost == pytest.approx(oracle_cost(costs, model, (6, 1), (6, 14)))
    for cell in ((6, 1), (6, 14)):
        d.update_cells([cell], 254)
        with pytest.raises(NoPathError, match="impassable now"):
            d.plan()
        d.update_cells([cell], 0)
        assert d.plan().cost == pytest.approx(13.0)
    d.update_cells([(6, 1)], 254)  # the robot steps aside and plans from there
    d.move_start((5, 1))
    costs[6, 1] = 254
    assert d.plan().cost == pytest.approx(oracle_cost(costs, model, (5, 1), (6, 14)))
