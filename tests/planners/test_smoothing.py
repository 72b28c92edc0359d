"""Line-of-sight smoothing against the reference Bresenham and greedy pass."""

from __future__ import annotations

import itertools
import math
import re

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from random_problems import problems
from reference import Reference, bresenham, is_subsequence, polyline_length

import planners
from planners import Costmap, CostmapError, CostModel, smooth_path


@settings(max_examples=300, deadline=None)
@given(st.integers(0, 15), st.integers(0, 15), st.integers(0, 15), st.integers(0, 15),
       st.lists(st.tuples(st.integers(0, 15), st.integers(0, 15)), max_size=3),
       st.booleans(), st.sampled_from([0, 40]))
def test_line_of_sight_is_bresenham(r0, c0, r1, c1, blocked, corner_cutting, graded):
    """smooth_path([A, A, C]) keeps the middle point iff A-C has no line of sight."""
    costs = np.zeros((16, 16), np.uint8)
    for cell in blocked:
        costs[cell] = 254
    costs[r0, c0] = costs[r1, c1] = 0
    if graded:
        costs[7, 3:12] = graded
    cm = Costmap(costs)
    model = CostModel.thesis(corner_cutting=corner_cutting)
    ref = Reference(cm, model)
    for theta in (0.0, float(graded), 2.0 * graded):
        got = smooth_path(cm, [(r0, c0), (r0, c0), (r1, c1)], threshold=theta, cost_model=model)
        sight = ref.line_of_sight((r0, c0), (r1, c1), theta)
        assert len(got) == (2 if sight else 3), (
            f"line {(r0, c0)}->{(r1, c1)} theta={theta}: reference says {sight}, "
            f"Bresenham cells {bresenham((r0, c0), (r1, c1))}")


def test_smoothing_respects_the_corner_rule():
    # the line (0, 0) -> (2, 2) is diagonal and squeezes between (0, 1)/(1, 0)-style corners
    costs = np.zeros((3, 3), np.uint8)
    costs[0, 1] = 254
    cm = Costmap(costs)
    path = [(0, 0), (1, 0), (1, 1), (2, 2)]
    assert smooth_path(cm, path, cost_model=CostModel.thesis()).tolist() == [
        [0, 0], [1, 0], [2, 2]]
    assert smooth_path(cm, path, cost_model=CostModel.thesis(corner_cutting=True)).tolist() == [
        [0, 0], [2, 2]]


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(problems(max_pairs=2), st.sampled_from([0.0, 10.0, 60.0, 252.0]))
def test_smooth_path_equals_the_reference_pass(p, theta):
    for s, g in p.pairs:
        try:
            path = planners.dijkstra(p.costmap, s, g, cost_model=p.model).path
        except planners.NoPathError:
            continue
        got = [tuple(c) for c in smooth_path(p.costmap, path, threshold=theta,
                                             cost_model=p.model).tolist()]
        cells = [tuple(c) for c in path.tolist()]
        assert got == p.ref.smooth(cells, theta)
        assert got[0] == cells[0] and got[-1] == cells[-1] and is_subsequence(got, cells)
        assert polyline_length(got) <= polyline_length(cells) + 1e-9
        for a, b in itertools.pairwise(got):
            assert all(p.ref.passable(c) for c in bresenham(a, b)), f"{a}->{b} crosses a wall"


def test_smooth_path_trivial_paths():
    cm = Costmap(np.zeros((4, 4), np.uint8))
    assert smooth_path(cm, np.zeros((0, 2), np.int64)).shape == (0, 2)
    assert smooth_path(cm, [(1, 1)]).tolist() == [[1, 1]]
    assert smooth_path(cm, [(1, 1), (1, 2)]).tolist() == [[1, 1], [1, 2]]
    assert smooth_path(cm, [(0, 0), (0, 1), (0, 2), (0, 3)]).tolist() == [[0, 0], [0, 3]]


@pytest.mark.parametrize(
    "path,threshold,what",
    [
        ([(0.5, 1.0), (1.0, 1.0)], 0.0, "integer"),
        ([(0, 0, 0)], 0.0, "(N, 2)"),
        ([0, 1], 0.0, "(N, 2)"),
        ([(0, 0), (4, 0)], 0.0, "outside"),
        ([(0, 0), (0, -1)], 0.0, "outside"),
        ([(0, 0), (0, 1)], -1.0, "threshold"),
        ([(0, 0), (0, 1)], math.nan, "threshold"),
    ],
)
def test_smooth_path_bad_input(path, threshold, what):
    cm = Costmap(np.zeros((4, 4), np.uint8))
    with pytest.raises(CostmapError, match=re.escape(what)):
        smooth_path(cm, path, threshold=threshold)



@settings(max_examples=60, deadline=None)
@given(st.integers(1, 30), st.integers(1, 30), st.sampled_from([0.0, 0.02, 0.2, 0.9]),
       st.integers(0, 2**32 - 1))
def test_chessboard_clearance_is_the_distance_transform(h, w, density, seed):
    """Against scipy's chessboard distance transform (which marks -1 where no cell is
    outside the mask), capped at 32767."""
    from scipy.ndimage import distance_transform_cdt

    from planners._kernels.smoothing import chessboard_clearance

    zero = np.random.default_rng(seed).random((h, w)) >= density
    want = distance_transform_cdt(zero, metric="chessboard").astype(np.int64)
    want[want < 0] = 32767
    want = np.minimum(want, 32767)
    got = chessboard_clearance(zero.ravel().astype(np.uint8), h, w).reshape(h, w)
    np.testing.assert_array_equal(got, want)


@pytest.mark.parametrize("density", [0.0, 0.003, 0.02, 0.1])
def test_the_windowed_walk_equals_the_full_one(density):
    """The theta = 0 walk, which skips the cells within the clearance of either end, gives
    the general walk's answer on 4,000 random lines per density, both corner rules."""
    from planners._kernels.smoothing import (
        chessboard_clearance,
        line_of_sight,
        zero_line_of_sight,
    )

    rng = np.random.default_rng(int(density * 1000))
    h, w = 40, 50
    for _ in range(40):
        passable = rng.random(h * w) >= density
        cval = np.where(rng.random(h * w) < 1.0 - density / 2, 0.0, 5.0)
        zero = (passable & (cval == 0)).astype(np.uint8)
        clearance = chessboard_clearance(zero, h, w)
        for _ in range(100):
            r0, r1 = (int(v) for v in rng.integers(0, h, 2))
            c0, c1 = (int(v) for v in rng.integers(0, w, 2))
            for corner_cutting in (False, True):
                want = line_of_sight(r0, c0, r1, c1, w, passable, cval, 0.0, corner_cutting)
                got = zero_line_of_sight(r0, c0, r1, c1, w, passable, zero, corner_cutting,
                                         clearance)
                assert got == want, f"line {(r0, c0)}->{(r1, c1)}, corners {corner_cutting}"
