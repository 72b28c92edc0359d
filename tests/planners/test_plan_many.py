"""plan_many: the same answers as plan, pair by pair, failures included, on threads."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from random_problems import problems

import planners
from planners import Costmap, InvalidCellError, NoPathError, PlanResult

SETTINGS = settings(max_examples=60, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


def outcome(fn, *args, **kw):
    """What a call gives: its result, or the PlanningError it raises."""
    try:
        return fn(*args, **kw)
    except planners.PlanningError as e:
        return e


def assert_same(a, b, label: str) -> None:
    if isinstance(a, planners.PlanningError):
        assert type(b) is type(a) and str(b) == str(a), f"{label}: {b!r} != {a!r}"
        return
    assert isinstance(b, PlanResult), f"{label}: {b!r}"
    assert b.planner == a.planner, label
    assert np.array_equal(b.path, a.path), f"{label}: paths differ"
    assert np.array_equal(b.waypoints, a.waypoints), f"{label}: waypoints differ"
    assert b.cost == a.cost and b.expansions == a.expansions, label
    assert b.length == a.length and b.max_cost == a.max_cost, label


@SETTINGS
@given(p=problems(max_pairs=6), planner=st.sampled_from(sorted(planners.PLANNERS)),
       threads=st.integers(1, 3))
def test_plan_many_equals_plan_pair_by_pair(p, planner, threads):
    starts = [s for s, _ in p.pairs]
    goals = [g for _, g in p.pairs]
    got = planners.plan_many(p.costmap, starts, goals, planner, threads=threads,
                             cost_model=p.model)
    assert len(got) == len(p.pairs)
    opt = p.ref.costs_from(starts)
    for k, (s, g) in enumerate(p.pairs):
        want = outcome(planners.plan, p.costmap, s, g, planner, cost_model=p.model)
        assert_same(want, got[k], f"{planner} pair {k} {s}->{g}")
        if isinstance(want, PlanResult):  # and against the independent oracle
            assert math.isclose(got[k].cost, opt[k][g], rel_tol=1e-9, abs_tol=1e-12)
        else:
            assert isinstance(want, NoPathError) and not math.isfinite(opt[k][g])


@pytest.fixture(scope="module")
def split() -> Costmap:
    occ = np.zeros((40, 60), bool)
    occ[:, 30] = True  # two halves
    occ[5, 5] = True
    return Costmap.from_occupancy(occ, inflation=None)


def test_failures_come_back_in_place_of_their_pairs(split):
    starts = np.array([(1, 1), (5, 5), (1, 1), (10, 10), (1, 1)])
    goals = np.array([(38, 28), (20, 20), (20, 50), (10, 10), (90, 1)])
    for threads in (1, 2):
        out = planners.plan_many(split, starts, goals, threads=threads)
        assert isinstance(out[0], PlanResult) and out[0].path[-1].tolist() == [38, 28]
        assert isinstance(out[1], InvalidCellError) and "impassable" in str(out[1])
        assert isinstance(out[2], NoPathError)
        assert isinstance(out[3], PlanResult) and out[3].cost == 0.0
        assert isinstance(out[4], InvalidCellError) and "outside" in str(out[4])


def test_many_pairs_on_two_threads_match_one_thread(split):
    rng = np.random.default_rng(3)
    free = np.argwhere(split.costs == 0)
    pick = free[rng.integers(len(free), size=(200, 2))]
    one = planners.plan_many(split, pick[:, 0], pick[:, 1], threads=1)
    two = planners.plan_many(split, pick[:, 0], pick[:, 1], threads=2)
    for k, (a, b) in enumerate(zip(one, two, strict=True)):
        assert_same(a, b, f"pair {k}")


def test_world_frame_and_options_reach_the_planner(split):
    s_xy = split.cell_to_world((2, 2))
    g_xy = split.cell_to_world((30, 20))
    (r,) = planners.plan_many(split, [s_xy], [g_xy], "astar", frame="world",
                              cost_model="uniform")
    assert r.planner == "astar" and r.path[0].tolist() == [2, 2]
    assert r.cost == planners.astar(split, (2, 2), (30, 20), cost_model="uniform").cost


@pytest.mark.parametrize(
    ("starts", "goals", "kw", "match"),
    [
        ([(1, 1)], [(2, 2), (3, 3)], {}, "starts has 1 pairs, goals 2"),
        (np.zeros((3, 3), int), np.zeros((3, 3), int), {}, r"shape \(N, 2\)"),
        ("ab", [(1, 1)], {}, "sequence of pairs"),
        ([(1, 1)], [(2, 2)], {"threads": 0}, "threads must be an int >= 1"),
        ([(1, 1)], [(2, 2)], {"planner": "nope"}, "unknown planner"),
    ],
)
def test_bad_batches_raise_for_all(split, starts, goals, kw, match):
    with pytest.raises((ValueError, TypeError), match=match):
        planners.plan_many(split, starts, goals, **kw)


def test_a_bad_option_raises_for_all(split):
    with pytest.raises(ValueError, match="heuristic_weight"):
        planners.plan_many(split, [(1, 1)], [(2, 2)], heuristic_weight=0.5)


def test_empty_batch(split):
    assert planners.plan_many(split, np.empty((0, 2), int), np.empty((0, 2), int)) == []
