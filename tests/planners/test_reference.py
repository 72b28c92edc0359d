"""The reference itself, against answers worked out by hand (so the oracle can be trusted)."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from reference import Reference, bresenham, edge_weight, is_subsequence

from planners import Costmap, CostModel

SQRT2 = math.sqrt(2.0)


def costmap(rows: list[list[int]]) -> Costmap:
    return Costmap(np.array(rows, dtype=np.uint8))


def test_edge_weight_by_hand():
    # thesis: 1 * (1 + (0 + 10) / 2 / 25 + 5 * 10) = 51.2
    assert edge_weight(1 / 25, 5, 0, 10, False) == pytest.approx(51.2, rel=1e-15)
    assert edge_weight(1 / 25, 5, 10, 0, True) == pytest.approx(SQRT2 * 51.2, rel=1e-15)
    assert edge_weight(0, 0, 200, 3, True) == SQRT2


def test_reference_graph_by_hand_2x2():
    ref = Reference(costmap([[0, 10], [0, 0]]), CostModel.thesis())
    g = ref.graph().toarray()
    assert g.shape == (4, 4)
    assert g[0, 1] == pytest.approx(51.2) and g[1, 0] == pytest.approx(51.2)
    assert g[0, 2] == pytest.approx(1.0)
    assert g[0, 3] == pytest.approx(SQRT2)
    assert g[1, 2] == pytest.approx(SQRT2 * 51.2)
    assert np.count_nonzero(g) == 12


def test_reference_corner_rule_and_passability():
    cm = costmap([[0, 254], [0, 0]])
    no_cut = Reference(cm, CostModel.uniform()).graph().toarray()
    cut = Reference(cm, CostModel.uniform(corner_cutting=True)).graph().toarray()
    # (0,0)-(1,1) passes (0,1) (lethal) and (1,0): allowed only with corner cutting
    assert no_cut[0, 3] == 0 and cut[0, 3] == pytest.approx(SQRT2)
    assert not no_cut[1].any() and not no_cut[:, 1].any()
    for cost in (253, 254, 255):
        g = Reference(costmap([[0, cost]]), CostModel.uniform()).graph().toarray()
        assert g[0, 1] == 0, cost
    g = Reference(costmap([[0, 252]]), CostModel.uniform()).graph().toarray()
    assert g[0, 1] == 1.0


def test_reference_unknown_cells():
    cm = costmap([[0, 255, 7]])
    model = CostModel.thesis(allow_unknown=True, unknown_cost=40)
    ref = Reference(cm, model)
    g = ref.graph().toarray()
    assert g[0, 1] == pytest.approx(1 + 0.04 * 20 + 5 * 40)
    assert g[1, 2] == pytest.approx(1 + 0.04 * 47 / 2 + 5 * 33)
    assert ref.costs_from([(0, 0)])[0, 0, 2] == pytest.approx(g[0, 1] + g[1, 2])
    assert np.isinf(Reference(cm, CostModel.thesis()).costs_from([(0, 0)])[0, 0, 2])


def test_reference_path_checks():
    ref = Reference(costmap([[0, 254], [0, 0]]), CostModel.uniform())
    assert ref.path_problems([(0, 0), (1, 0), (1, 1)], (0, 0), (1, 1)) == []
    assert ref.path_problems([(0, 0), (1, 1)], (0, 0), (1, 1))  # corner cut
    assert ref.path_problems([(0, 0), (0, 1), (1, 1)], (0, 0), (1, 1))  # lethal cell
    assert ref.path_problems([(0, 0), (1, 0)], (0, 0), (1, 1))  # wrong end
    assert ref.path_problems([(1, 0), (1, 1)], (0, 0), (1, 1))  # wrong start
    assert ref.path_problems([(0, 0), (0, 0), (1, 0), (1, 1)], (0, 0), (1, 1))  # no move
    assert ref.path_cost([(0, 0), (1, 0), (1, 1)]) == 2.0


def test_bresenham_by_hand():
    assert bresenham((0, 0), (0, 3)) == [(0, 0), (0, 1), (0, 2), (0, 3)]
    assert bresenham((0, 0), (3, 3)) == [(0, 0), (1, 1), (2, 2), (3, 3)]
    assert bresenham((0, 0), (1, 2)) == [(0, 0), (0, 1), (1, 2)]  # half -> toward start
    assert bresenham((0, 0), (1, -2)) == [(0, 0), (0, -1), (1, -2)]
    assert bresenham((0, 0), (-1, 3)) == [(0, 0), (0, 1), (-1, 2), (-1, 3)]
    assert bresenham((5, 5), (5, 5)) == [(5, 5)]


@settings(max_examples=200, deadline=None)
@given(st.integers(-30, 30), st.integers(-30, 30), st.integers(-30, 30), st.integers(-30, 30))
def test_bresenham_properties(r0, c0, r1, c1):
    cells = bresenham((r0, c0), (r1, c1))
    assert cells[0] == (r0, c0) and cells[-1] == (r1, c1)
    assert len(cells) == max(abs(r1 - r0), abs(c1 - c0)) + 1
    for (a, b), (c, d) in itertools.pairwise(cells):
        assert max(abs(c - a), abs(d - b)) == 1
    # every cell lies within half a cell of the true line along the minor axis
    n = len(cells) - 1
    for i, (r, c) in enumerate(cells):
        if n:
            assert abs(r - (r0 + (r1 - r0) * i / n)) <= 0.5 + 1e-12
            assert abs(c - (c0 + (c1 - c0) * i / n)) <= 0.5 + 1e-12


def test_reference_smoothing_by_hand():
    free = Reference(costmap([[0] * 5 for _ in range(5)]), CostModel.thesis())
    assert free.smooth([(0, 0), (1, 1), (2, 2), (2, 3)]) == [(0, 0), (2, 3)]
    walled = Reference(costmap([[0, 0, 0], [0, 254, 0], [0, 0, 0]]), CostModel.thesis())
    path = [(0, 0), (0, 1), (0, 2), (1, 2), (2, 2)]
    assert walled.smooth(path) == [(0, 0), (0, 2), (2, 2)]
    graded = Reference(costmap([[0, 9, 0]]), CostModel.thesis())
    assert graded.smooth([(0, 0), (0, 1), (0, 2)], threshold=0) == [(0, 0), (0, 1), (0, 2)]
    assert graded.smooth([(0, 0), (0, 1), (0, 2)], threshold=8) == [(0, 0), (0, 1), (0, 2)]
    assert graded.smooth([(0, 0), (0, 1), (0, 2)], threshold=9) == [(0, 0), (0, 2)]  # mean 3
    # highest 9 <= 9 but mean 27 / 5 > 9 / 2: no line of sight
    band = Reference(costmap([[0, 9, 9, 9, 0]]), CostModel.thesis())
    assert not band.line_of_sight((0, 0), (0, 4), threshold=9)
    assert band.line_of_sight((0, 0), (0, 4), threshold=10.8)
    assert is_subsequence([(0, 0), (0, 2)], [(0, 0), (0, 1), (0, 2)])
    assert not is_subsequence([(0, 2), (0, 0)], [(0, 0), (0, 1), (0, 2)])
