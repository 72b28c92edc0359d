"""Property tests: every planner is exact against scipy's Dijkstra on the reference graph.

Random costmaps up to 64 x 64, obstacle density 0-40 %, thesis inflation radius 0-6, walls,
unknown cells and raw random costs; both presets, corner cutting on and off, unknown space
allowed or not. The oracle is ``scipy.sparse.csgraph.dijkstra`` on the graph the reference
(tests/planners/reference.py) builds from the written rules.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from random_problems import Problem, problems
from reference import Reference, is_subsequence, polyline_length

import planners
from planners import Landmarks, NoPathError, PlanResult

REL = 1e-9
SETTINGS = settings(max_examples=250, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


def same_cost(a: float, b: float, rel: float = REL) -> bool:
    return math.isclose(a, b, rel_tol=rel, abs_tol=1e-12)


def check_result(p: Problem, r: PlanResult, start, goal, optimum: float | None,
                 threshold: float = 0.0) -> None:
    """Everything a result must satisfy, checked independently of the package."""
    ref = p.ref
    label = f"{r.planner} {start}->{goal}"
    assert r.path.dtype == np.int64 and r.path.ndim == 2 and r.path.shape[1] == 2, label
    ref.assert_valid_path(r.path, start, goal)
    summed = ref.path_cost(r.path)
    assert same_cost(r.cost, summed, 1e-12), f"{label}: cost {r.cost!r} != path sum {summed!r}"
    if optimum is not None:
        assert same_cost(r.cost, optimum), f"{label}: cost {r.cost!r}, scipy {optimum!r}"
    path = [tuple(c) for c in r.path.tolist()]
    steps = np.abs(np.diff(r.path, axis=0)).sum(axis=1)
    length = (np.count_nonzero(steps == 1) + math.sqrt(2) * np.count_nonzero(steps == 2))
    assert r.length == pytest.approx(length * p.costmap.resolution, rel=1e-12, abs=1e-12), label
    assert r.max_cost == max(int(p.costmap.costs[c]) for c in path), label
    assert r.expansions >= 0 and r.seconds >= 0 and r.preprocessing_seconds >= 0, label
    # waypoints: a subsequence with the same ends, no longer, every segment in line of sight
    wps = [tuple(c) for c in r.waypoints.tolist()]
    assert wps[0] == path[0] and wps[-1] == path[-1], f"{label}: waypoint ends {wps[0]}, {wps[-1]}"
    assert is_subsequence(wps, path), f"{label}: waypoints {wps} not a subsequence of the path"
    assert polyline_length(wps) <= polyline_length(path) + 1e-9, label
    assert r.waypoints_length <= r.length + 1e-9, label
    for a, b in itertools.pairwise(wps):
        # consecutive path cells need no line of sight (the raw path is already valid)
        if max(abs(a[0] - b[0]), abs(a[1] - b[1])) > 1:
            assert ref.line_of_sight(a, b, threshold), f"{label}: no line of sight {a}->{b}"
    assert wps == ref.smooth(path, threshold), f"{label}: waypoints differ from the greedy pass"


def run_all(p: Problem, threshold: float = 0.0, **mlb_options) -> None:
    starts = [s for s, _ in p.pairs]
    dist = p.ref.costs_from(starts)
    for k, (s, g) in enumerate(p.pairs):
        opt = float(dist[k][g])
        for name, fn in planners.PLANNERS.items():
            kw = dict(cost_model=p.model, smoothing_threshold=threshold)
            if name == "mlb_astar":
                kw.update(mlb_options)
            if math.isinf(opt):
                with pytest.raises(NoPathError):
                    fn(p.costmap, s, g, **kw)
                continue
            check_result(p, fn(p.costmap, s, g, **kw), s, g, opt, threshold)


@SETTINGS
@given(problems())
def test_every_planner_matches_scipy(p: Problem):
    run_all(p)


@SETTINGS
@given(problems(max_pairs=2), st.sampled_from([0.0, 5.0, 40.0, 120.0]))
def test_planners_with_smoothing_threshold(p: Problem, threshold: float):
    run_all(p, threshold=threshold)


@SETTINGS
@given(problems(max_pairs=3), st.data())
def test_mlb_astar_with_explicit_landmarks(p: Problem, data):
    how = data.draw(st.sampled_from(["sectors", "farthest", "thesis", "coverage", "cells"]))
    if how == "cells":
        cells = p.ref.passable_cells()
        picks = data.draw(st.lists(st.integers(0, len(cells) - 1), min_size=1, max_size=6,
                                   unique=True))
        lm = Landmarks.build(p.costmap, p.model, cells=[cells[i] for i in picks])
        assert [tuple(c) for c in lm.cells.tolist()] == [cells[i] for i in picks]
    else:
        count = data.draw(st.integers(1, 24))
        lm = Landmarks.build(p.costmap, p.model, count=count, strategy=how)
        assert 1 <= lm.count <= (5 if how == "thesis" else count)
    # the tables are exact costs from each landmark (scipy), inf where unreachable
    lm_cells = [tuple(c) for c in lm.cells.tolist()]
    assert len(set(lm_cells)) == len(lm_cells), f"duplicate landmarks {lm_cells}"
    for c in lm_cells:
        assert p.ref.passable(c), f"landmark {c} is impassable"
    want = p.ref.costs_from(lm_cells).reshape(len(lm_cells), -1).T
    assert lm.table.shape == want.shape
    assert np.array_equal(np.isinf(lm.table), np.isinf(want))
    fin = np.isfinite(want)
    np.testing.assert_allclose(lm.table[fin], want[fin], rtol=1e-12, atol=1e-12)
    run_all(p, landmarks=lm)


@SETTINGS
@given(problems(max_pairs=3), st.floats(1.0, 3.0))
def test_weighted_search_stays_within_its_bound(p: Problem, w: float):
    dist = p.ref.costs_from([s for s, _ in p.pairs])
    for k, (s, g) in enumerate(p.pairs):
        opt = float(dist[k][g])
        for fn in (planners.astar, planners.bidirectional_astar, planners.mlb_astar):
            if math.isinf(opt):
                with pytest.raises(NoPathError):
                    fn(p.costmap, s, g, cost_model=p.model, heuristic_weight=w)
                continue
            r = fn(p.costmap, s, g, cost_model=p.model, heuristic_weight=w)
            check_result(p, r, s, g, None)
            assert r.cost >= opt * (1 - REL) - 1e-12, f"{r.planner}: {r.cost} below optimum {opt}"
            assert r.cost <= w * opt + 1e-9, f"{r.planner} w={w}: {r.cost} > w * {opt}"


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(problems(max_pairs=1))
def test_to_csgraph_equals_the_reference_graph(p: Problem):
    got = planners.to_csgraph(p.costmap, p.model).tocsr()
    want = p.ref.graph()
    assert got.shape == want.shape
    got.sort_indices()
    want.sort_indices()
    assert np.array_equal(got.indptr, want.indptr), "edge sets differ"
    assert np.array_equal(got.indices, want.indices), "edge sets differ"
    np.testing.assert_allclose(got.data, want.data, rtol=1e-13)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(problems(max_pairs=1))
def test_distance_field_equals_scipy(p: Problem):
    s = p.pairs[0][0]
    got = planners.distance_field(p.costmap, s, cost_model=p.model)
    want = p.ref.costs_from([s])[0]
    assert got.shape == want.shape
    assert np.array_equal(np.isinf(got), np.isinf(want))
    fin = np.isfinite(want)
    np.testing.assert_allclose(got[fin], want[fin], rtol=REL, atol=1e-12)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(problems(max_pairs=2))
def test_plan_dispatches_by_name(p: Problem):
    dist = p.ref.costs_from([s for s, _ in p.pairs])
    for k, (s, g) in enumerate(p.pairs):
        for name in planners.PLANNERS:
            if math.isinf(dist[k][g]):
                with pytest.raises(NoPathError):
                    planners.plan(p.costmap, s, g, name, cost_model=p.model)
                continue
            r = planners.plan(p.costmap, s, g, name, cost_model=p.model)
            assert r.planner == name
            assert same_cost(r.cost, float(dist[k][g]))


def test_start_equals_goal():
    cm = planners.Costmap.from_occupancy(np.zeros((5, 6), bool))
    for name in planners.PLANNERS:
        r = planners.plan(cm, (2, 3), (2, 3), name)
        assert r.cost == 0.0 and r.path.tolist() == [[2, 3]] and r.waypoints.tolist() == [[2, 3]]
        assert r.length == 0.0


def test_result_is_frozen_and_read_only():
    cm = planners.Costmap.from_occupancy(np.zeros((5, 6), bool))
    r = planners.plan(cm, (0, 0), (4, 5))
    with pytest.raises(AttributeError):
        r.cost = 0.0  # type: ignore[misc]
    with pytest.raises(ValueError):
        r.path[0, 0] = 3
    assert r.path_xy.shape == (len(r.path), 2)
    np.testing.assert_allclose(r.path_xy[0], cm.cell_to_world((0, 0)))


@pytest.mark.parametrize("stages", [
    (("uni", None),),
    (("nba", None),),
    (("nba", 0), ("uni", None)),  # every query hands over from NBA*
    (("uni", 0), ("nba", 0), ("uni", None)),  # ... and from the one-sided search
])
def test_mlb_astar_is_exact_with_every_stage_plan(monkeypatch, stages):
    """Each search MLB A* can run, and each hand-over after a budget, gives the optimum."""
    from planners import _core

    monkeypatch.setattr(_core, "MLB_STAGES", stages)
    monkeypatch.setattr(_core, "BUDGET_FLOOR", 1)
    rng = np.random.default_rng(5)
    for _ in range(40):
        occ = rng.random((30, 40)) < 0.25
        cm = planners.Costmap.from_occupancy(occ, inflation=planners.ThesisInflation(radius=3))
        ref = Reference(cm, planners.CostModel.thesis())
        free = np.argwhere(cm.costs < 253)
        s, t = (tuple(int(v) for v in free[i]) for i in rng.choice(len(free), 2, replace=False))
        want = ref.costs_from([s])[0][t]
        if np.isinf(want):
            continue
        r = planners.mlb_astar(cm, s, t)
        assert r.cost == pytest.approx(want, rel=1e-9)
        ref.assert_valid_path(r.path, s, t)


def test_search_stages_sets_the_stages_for_the_block_and_refuses_bad_ones():
    from planners import _core

    cm = planners.Costmap.from_occupancy(np.zeros((30, 40), bool), inflation=None)
    want = planners.dijkstra(cm, (0, 0), (29, 39)).cost
    default = _core.MLB_STAGES
    with planners.search_stages([("nba", 0), ("uni", None)]):
        assert _core.MLB_STAGES == (("nba", 0), ("uni", None))
        assert planners.mlb_astar(cm, (0, 0), (29, 39)).cost == pytest.approx(want, rel=1e-9)
    assert _core.MLB_STAGES == default
    for bad, message in (([], "at least one"), ([("dfs", None)], "kind in"),
                         ([("uni", 3)], "last stage takes no budget"),
                         ([("nba", -1), ("uni", None)], "int >= 0"),
                         ([("nba", 2.5), ("uni", None)], "int >= 0"), (["uni"], "kind in")):
        with pytest.raises(ValueError, match=message), planners.search_stages(bad):
            pass
    assert _core.MLB_STAGES == default
