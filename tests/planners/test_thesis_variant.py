"""variant="thesis": the thesis's MLB A* as published runs, is valid, and is not optimal."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from random_problems import Problem, problems
from reference import Reference

import planners
from planners import Costmap, NoPathError, ThesisInflation


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(problems())
def test_thesis_variant_is_valid_and_never_below_the_optimum(p: Problem):
    dist = p.ref.costs_from([s for s, _ in p.pairs])
    for k, (s, g) in enumerate(p.pairs):
        opt = float(dist[k][g])
        if math.isinf(opt):
            with pytest.raises(NoPathError):
                planners.mlb_astar(p.costmap, s, g, cost_model=p.model, variant="thesis")
            continue
        r = planners.mlb_astar(p.costmap, s, g, cost_model=p.model, variant="thesis")
        assert r.planner == "mlb_astar[thesis]"
        p.ref.assert_valid_path(r.path, s, g)
        assert math.isclose(r.cost, p.ref.path_cost(r.path), rel_tol=1e-12, abs_tol=1e-12)
        assert r.cost >= opt * (1 - 1e-9) - 1e-12


def test_thesis_variant_is_sometimes_strictly_worse():
    worse = total = 0
    for seed in range(4):
        rng = np.random.default_rng(seed)
        cm = Costmap.from_occupancy(rng.random((48, 48)) < 0.2, inflation=ThesisInflation(4))
        ref = Reference(cm, planners.CostModel.thesis())
        free = ref.passable_cells()
        pairs = [(free[i], free[j]) for i, j in rng.integers(0, len(free), size=(10, 2))]
        dist = ref.costs_from([s for s, _ in pairs])
        for k, (s, g) in enumerate(pairs):
            opt = float(dist[k][g])
            if math.isinf(opt):
                continue
            total += 1
            thesis = planners.mlb_astar(cm, s, g, variant="thesis").cost
            exact = planners.mlb_astar(cm, s, g).cost
            assert math.isclose(exact, opt, rel_tol=1e-9)
            worse += thesis > opt * (1 + 1e-6)
    assert total >= 20
    assert worse >= 1, f"the thesis variant was optimal on all {total} queries"
