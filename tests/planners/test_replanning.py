"""Replanner: every replan after random edits equals scipy's optimum on the edited map;
tables are kept exactly while no move got cheaper, and rebuilt otherwise."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from reference import Reference

import planners
from planners import Costmap, CostModel, NoPathError, Replanner, ThesisInflation


@settings(max_examples=30, deadline=None)
@given(
    seed=st.integers(0, 2**31 - 1),
    size=st.tuples(st.integers(6, 28), st.integers(6, 28)),
    preset=st.sampled_from(["thesis", "uniform"]),
    corner=st.booleans(),
    raise_only=st.booleans(),
)
def test_replans_match_scipy_after_random_edits(seed, size, preset, corner, raise_only) -> None:
    rng = np.random.default_rng(seed)
    occ = rng.random(size) < 0.15
    cm = Costmap.from_occupancy(occ, inflation=ThesisInflation(radius=int(rng.integers(0, 4))))
    model = CostModel.preset(preset, corner_cutting=corner)
    rp = Replanner(cm, cost_model=model)
    costs = np.array(cm.costs)
    for _ in range(6):
        ref = Reference(Costmap(costs), model)
        free = np.argwhere(costs < 253)
        if len(free) < 2:
            return
        s, t = (tuple(int(v) for v in free[i]) for i in rng.choice(len(free), 2, replace=False))
        want = ref.costs_from([s])[0][t]
        for name in planners.PLANNERS:
            if np.isinf(want):
                with pytest.raises(NoPathError):
                    rp.plan(s, t, name)
                continue
            r = rp.plan(s, t, name)
            assert r.cost == pytest.approx(want, rel=1e-9), (name, rp.tables_stale)
            ref.assert_valid_path(r.path, s, t)
        k = int(rng.integers(1, 8))
        cells = np.argwhere(np.ones_like(costs, bool))[rng.choice(costs.size, k)]
        old = costs[cells[:, 0], cells[:, 1]].astype(int)
        new = rng.integers(0, 256, k)
        if raise_only:
            new = np.maximum(new, old)
        costs[cells[:, 0], cells[:, 1]] = new
        rp.update_cells(cells, new.astype(np.uint8))
        assert np.array_equal(rp.costmap.costs, costs)


def test_obstacles_keep_the_tables_and_openings_rebuild_them() -> None:
    occ = np.zeros((60, 90), bool)
    occ[[0, -1], :] = occ[:, [0, -1]] = True
    cm = Costmap.from_occupancy(occ, inflation=None)
    rp = Replanner(cm, cost_model="uniform")
    first = rp.plan((30, 5), (30, 84))
    wall = [(r, 45) for r in range(1, 50)]
    rp.update_cells(wall, 254)  # only removes moves: the tables stay lower bounds
    assert not rp.tables_stale
    kept = rp.plan((30, 5), (30, 84))
    assert kept.preprocessing_seconds == 0.0 and rp.rebuilds == 0
    assert kept.cost > first.cost
    fresh = planners.dijkstra(rp.costmap, (30, 5), (30, 84), cost_model="uniform")
    assert kept.cost == pytest.approx(fresh.cost, rel=1e-12)
    rp.update_cells(wall[20:25], 0)  # a door opens: moves get cheaper
    assert rp.tables_stale
    rebuilt = rp.plan((30, 5), (30, 84))
    assert rp.rebuilds == 1 and rebuilt.preprocessing_seconds > 0 and not rp.tables_stale
    fresh = planners.dijkstra(rp.costmap, (30, 5), (30, 84), cost_model="uniform")
    assert rebuilt.cost == pytest.approx(fresh.cost, rel=1e-12)


def test_a_rising_cost_can_make_a_move_cheaper_under_the_thesis_model() -> None:
    costs = np.zeros((5, 5), np.uint8)
    costs[2, 3] = 100  # move (2,2)->(2,3) pays beta * 100
    rp = Replanner(Costmap(costs))
    rp.plan((2, 0), (2, 4))
    rp.update_cells([(2, 2)], 100)  # (2,2) rises to meet (2,3): that move gets cheaper
    assert rp.tables_stale


def test_bad_input() -> None:
    rp = Replanner(Costmap.from_occupancy(np.zeros((8, 8), bool)))
    with pytest.raises(ValueError, match="unknown planner"):
        rp.plan((0, 0), (7, 7), "rrt")
    with pytest.raises(planners.InvalidCellError, match="outside"):
        rp.update_cells([(8, 0)], 0)
    with pytest.raises(planners.CostmapError, match="shape"):
        rp.update(Costmap.from_occupancy(np.zeros((4, 4), bool)))
    rp.update_cells([(3, 3)], 254)
    with pytest.raises(planners.InvalidCellError, match="impassable"):
        rp.plan((3, 3), (7, 7))
