"""Costmap: inflation against independent computations, images, coordinates, frames."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from random_problems import problems
from scipy import ndimage

import planners
from planners import (
    INSCRIBED,
    LETHAL,
    UNKNOWN,
    Costmap,
    CostModel,
    InvalidCellError,
    Nav2Inflation,
    ThesisInflation,
)

occupancies = st.integers(1, 40).flatmap(
    lambda h: st.integers(1, 40).flatmap(
        lambda w: st.tuples(st.integers(0, 2**32 - 1), st.floats(0.0, 0.5)).map(
            lambda a: np.random.default_rng(a[0]).random((h, w)) < a[1]
        )
    )
)


def brute_distance(occ: np.ndarray) -> np.ndarray:
    """Euclidean distance [cells] from each cell centre to the nearest obstacle centre."""
    obs = np.argwhere(occ)
    cells = np.argwhere(np.ones_like(occ))
    if len(obs) == 0:
        return np.full(occ.shape, np.inf)
    d2 = ((cells[:, None, :] - obs[None, :, :]) ** 2).sum(axis=2).min(axis=1)
    return np.sqrt(d2).reshape(occ.shape)


def thesis_costs(occ: np.ndarray, r: int, distance: np.ndarray) -> np.ndarray:
    want = np.zeros(occ.shape, dtype=np.uint8)
    if r > 0:
        band = ~occ & (distance <= r)
        want[band] = np.clip(253.0 * np.exp(-distance[band] / (r / 3.0)), 1, 253).astype(np.uint8)
    want[occ] = LETHAL
    return want


@settings(max_examples=150, deadline=None)
@given(occupancies, st.integers(0, 8))
def test_thesis_inflation_matches_the_formula(occ, r):
    cm = Costmap.from_occupancy(occ, inflation=ThesisInflation(radius=r))
    assert cm.costs.dtype == np.uint8 and cm.shape == occ.shape
    # the brief's computation (scipy's EDT) and a brute-force distance
    edt = ndimage.distance_transform_edt(~occ) if occ.any() else np.full(occ.shape, np.inf)
    np.testing.assert_array_equal(cm.costs, thesis_costs(occ, r, edt))
    np.testing.assert_array_equal(cm.costs, thesis_costs(occ, r, brute_distance(occ)))


def test_thesis_inflation_by_hand():
    occ = np.zeros((3, 12), bool)
    occ[:, 0] = True
    costs = Costmap.from_occupancy(occ, inflation=ThesisInflation(radius=6)).costs
    # d = 1..6: 253 * exp(-d / 2) = 153.4, 93.1, 56.5, 34.2, 20.8, 12.6; d = 7.. -> 0
    assert costs[1].tolist() == [254, 153, 93, 56, 34, 20, 12, 0, 0, 0, 0, 0]
    assert Costmap.from_occupancy(occ, inflation=ThesisInflation(radius=0)).costs[1].tolist() == (
        [254] + [0] * 11)
    # the default is the thesis's radius 5
    assert np.array_equal(Costmap.from_occupancy(occ).costs,
                          Costmap.from_occupancy(occ, inflation=ThesisInflation(radius=5)).costs)
    # inflation=None: no band at all
    assert Costmap.from_occupancy(occ, inflation=None).costs[1].tolist() == [254] + [0] * 11
    # at d = r the cost is 253 exp(-3) = 12.6 for every r; beyond r it is 0
    big = np.zeros((1, 30), bool)
    big[0, 0] = True
    row = Costmap.from_occupancy(big, inflation=ThesisInflation(radius=20)).costs[0]
    assert row[20] == 12 and row[21] == 0 and row[1] == 217  # 253 exp(-0.15) = 217.9


def test_thesis_inflation_inscribed_radius():
    occ = np.zeros((1, 10), bool)
    occ[0, 0] = True
    infl = ThesisInflation(radius=6, inscribed_radius=0.1)  # 2 cells at 0.05 m
    costs = Costmap.from_occupancy(occ, inflation=infl, resolution=0.05).costs[0]
    assert costs[:4].tolist() == [254, 253, 253, 56]


def nav2_costs(occ, res, inflation: Nav2Inflation) -> np.ndarray:
    d = ndimage.distance_transform_edt(~occ) * res if occ.any() else np.full(occ.shape, np.inf)
    want = np.zeros(occ.shape, dtype=np.uint8)
    band = ~occ & (d <= inflation.inflation_radius)
    want[band] = (252.0 * np.exp(-inflation.cost_scaling_factor *
                                 (d[band] - inflation.inscribed_radius))).astype(np.uint8)
    want[~occ & (d <= inflation.inscribed_radius)] = INSCRIBED
    want[occ] = LETHAL
    return want


def test_nav2_inflation_by_hand():
    occ = np.zeros((3, 10), bool)
    occ[:, 0] = True
    infl = Nav2Inflation(inscribed_radius=1.0, inflation_radius=3.0, cost_scaling_factor=1.0)
    row = Costmap.from_occupancy(occ, inflation=infl, resolution=0.5).costs[1]
    # 0.5, 1.0 m: inscribed; 1.5 .. 3.0 m: 252 exp(-(d - 1)) = 152.8, 92.7, 56.2, 34.1; then 0
    assert row.tolist() == [254, 253, 253, 152, 92, 56, 34, 0, 0, 0]


@settings(max_examples=100, deadline=None)
@given(occupancies, st.sampled_from([0.05, 0.1, 0.25]), st.floats(0.0, 0.5), st.floats(0.0, 1.5),
       st.floats(0.5, 20.0))
def test_nav2_inflation_matches_the_formula(occ, res, inscribed, extra, scaling):
    infl = Nav2Inflation(inscribed_radius=inscribed, inflation_radius=inscribed + extra,
                         cost_scaling_factor=scaling)
    cm = Costmap.from_occupancy(occ, inflation=infl, resolution=res)
    want = nav2_costs(occ, res, infl)
    np.testing.assert_array_equal(cm.costs, want)
    # Nav2's convention: graded cells stay below inscribed, inscribed ones are impassable
    free = ~occ
    assert (cm.costs[free] <= INSCRIBED).all()


def test_unknown_cells():
    occ = np.zeros((4, 4), bool)
    occ[0, 0] = True
    unk = np.zeros((4, 4), bool)
    unk[0, 0] = unk[3, 3] = True
    cm = Costmap.from_occupancy(occ, unknown=unk, inflation=ThesisInflation(radius=2))
    assert cm.costs[3, 3] == UNKNOWN and cm.costs[0, 0] == LETHAL  # obstacles win
    # unknown cells do not inflate: (3, 2) gets only the obstacle's gradient
    ref = Costmap.from_occupancy(occ, inflation=ThesisInflation(radius=2))
    assert cm.costs[3, 2] == ref.costs[3, 2]


@settings(max_examples=50, deadline=None)
@given(arrays(np.uint8, st.tuples(st.integers(1, 20), st.integers(1, 20))), st.booleans())
def test_from_image(img, flip_rgb):
    cm = Costmap.from_image(img, inflation=ThesisInflation(radius=0))
    # pixel < 128 is an obstacle; the image's first row is the top (largest y, last row)
    want = np.where(img[::-1] < 128, LETHAL, 0).astype(np.uint8)
    np.testing.assert_array_equal(cm.costs, want)
    if flip_rgb:
        rgb = np.stack([img, img, img], axis=2)
        np.testing.assert_array_equal(Costmap.from_image(rgb, inflation=ThesisInflation(0)).costs,
                                      want)
        rgba = np.concatenate([rgb, np.zeros_like(rgb[..., :1])], axis=2)
        np.testing.assert_array_equal(
            Costmap.from_image(rgba, inflation=ThesisInflation(0)).costs, want)


def test_from_image_threshold_and_flip_by_hand():
    img = np.array([[0, 127], [128, 255]], dtype=np.uint8)
    cm = Costmap.from_image(img, inflation=ThesisInflation(radius=0))
    assert cm.costs.tolist() == [[0, 0], [254, 254]]
    with pytest.raises(planners.CostmapError, match="image"):
        Costmap.from_image(np.zeros((2, 2, 2, 2), np.uint8))


def test_costmap_is_an_immutable_copy():
    src = np.zeros((3, 3), np.uint8)
    cm = Costmap(src, resolution=0.1, origin=(1, 2))
    src[0, 0] = 254
    assert cm.costs[0, 0] == 0
    with pytest.raises(ValueError):
        cm.costs[0, 0] = 1
    assert cm.resolution == 0.1 and cm.origin == (1.0, 2.0)
    assert cm.shape == (3, 3) and cm.size_m == pytest.approx((0.3, 0.3))
    assert cm.in_bounds((2, 2)) and not cm.in_bounds((3, 0)) and not cm.in_bounds((0, -1))


def test_fingerprint():
    a = Costmap(np.zeros((3, 4), np.uint8))
    assert a.fingerprint() == Costmap(np.zeros((3, 4), np.uint8)).fingerprint()
    assert a.fingerprint() != Costmap(np.zeros((4, 3), np.uint8)).fingerprint()
    c = np.zeros((3, 4), np.uint8)
    c[1, 1] = 1
    assert a.fingerprint() != Costmap(c).fingerprint()


resolutions = st.sampled_from([0.05, 0.1, 0.25, 1.0, 0.033])
origins = st.tuples(st.floats(-100, 100), st.floats(-100, 100))


@settings(max_examples=200, deadline=None)
@given(st.integers(-10_000, 10_000), st.integers(-10_000, 10_000), resolutions, origins)
def test_cell_world_round_trip(r, c, res, origin):
    xy = planners.cell_to_world((r, c), res, origin)
    # the centre of cell (r, c): x grows with the column, y with the row
    assert xy[0] == pytest.approx(origin[0] + (c + 0.5) * res, abs=1e-9)
    assert xy[1] == pytest.approx(origin[1] + (r + 0.5) * res, abs=1e-9)
    assert planners.world_to_cell(xy, res, origin).tolist() == [r, c]


@settings(max_examples=200, deadline=None)
@given(st.floats(-500, 500), st.floats(-500, 500), resolutions, origins)
def test_world_cell_round_trip(x, y, res, origin):
    rc = planners.world_to_cell((x, y), res, origin)
    centre = planners.cell_to_world(rc, res, origin)
    assert abs(centre[0] - x) <= res / 2 + 1e-9 and abs(centre[1] - y) <= res / 2 + 1e-9
    # the point lies in the cell [origin + col * res, origin + (col + 1) * res)
    assert origin[0] + rc[1] * res <= x + 1e-9 and x < origin[0] + (rc[1] + 1) * res + 1e-9


def test_conversions_by_hand():
    # a ROS map: origin = lower-left pixel corner at (-10, -10), 0.05 m/cell
    assert planners.world_to_cell((-10.0, -10.0), 0.05, (-10, -10)).tolist() == [0, 0]
    assert planners.world_to_cell((-9.951, -9.999), 0.05, (-10, -10)).tolist() == [0, 0]
    assert planners.world_to_cell((-9.949, -9.949), 0.05, (-10, -10)).tolist() == [1, 1]
    assert planners.world_to_cell((0.12, 0.07), 0.05).tolist() == [1, 2]
    np.testing.assert_allclose(planners.cell_to_world((1, 2), 0.05), (0.125, 0.075))
    pts = planners.world_to_cell([(0.0, 0.0), (1.0, 0.5)], 0.5)
    assert pts.tolist() == [[0, 0], [1, 2]]
    np.testing.assert_allclose(planners.cell_to_world([(0, 0), (1, 2)], 0.5),
                               [(0.25, 0.25), (1.25, 0.75)])
    with pytest.raises(ValueError):
        planners.world_to_cell((1.0, 2.0, 3.0), 0.05)
    cm = Costmap(np.zeros((4, 4), np.uint8), resolution=0.5, origin=(-1.0, 2.0))
    assert cm.world_to_cell((-0.9, 2.1)).tolist() == [0, 0]
    np.testing.assert_allclose(cm.cell_to_world((3, 1)), (-1.0 + 0.75, 2.0 + 1.75))


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(problems(max_pairs=2), st.sampled_from([0.05, 0.2, 1.0]), origins, st.data())
def test_world_frame_planning_equals_cell_planning(p, res, origin, data):
    cm = Costmap(p.costmap.costs, resolution=res, origin=origin)
    for s, g in p.pairs:
        # any point inside the cells, not just their centres
        fs = data.draw(st.tuples(st.floats(0.01, 0.99), st.floats(0.01, 0.99)))
        fg = data.draw(st.tuples(st.floats(0.01, 0.99), st.floats(0.01, 0.99)))
        sxy = (origin[0] + (s[1] + fs[0]) * res, origin[1] + (s[0] + fs[1]) * res)
        gxy = (origin[0] + (g[1] + fg[0]) * res, origin[1] + (g[0] + fg[1]) * res)
        assert cm.world_to_cell(sxy).tolist() == list(s)
        for name, fn in planners.PLANNERS.items():
            try:
                want = fn(cm, s, g, cost_model=p.model)
            except planners.NoPathError:
                with pytest.raises(planners.NoPathError):
                    fn(cm, sxy, gxy, cost_model=p.model, frame="world")
                continue
            got = fn(cm, sxy, gxy, cost_model=p.model, frame="world")
            assert got.cost == want.cost, name
            np.testing.assert_array_equal(got.path, want.path)
            assert got.length == pytest.approx(want.length)
            np.testing.assert_allclose(got.path_xy, cm.cell_to_world(got.path))
            np.testing.assert_allclose(got.waypoints_xy, cm.cell_to_world(got.waypoints))


def test_world_frame_errors_name_the_point():
    cm = Costmap(np.zeros((4, 4), np.uint8), resolution=0.5, origin=(-1.0, 2.0))
    with pytest.raises(InvalidCellError, match=r"x=-1\.1 m"):
        planners.plan(cm, (-1.1, 2.1), (0.0, 3.0), frame="world")
    with pytest.raises(InvalidCellError, match="finite"):
        planners.plan(cm, (math.nan, 2.1), (0.0, 3.0), frame="world")
    costs = np.zeros((4, 4), np.uint8)
    costs[0, 0] = LETHAL
    with pytest.raises(InvalidCellError, match="254"):
        planners.plan(Costmap(costs, resolution=0.5, origin=(-1.0, 2.0)), (-0.9, 2.1), (0.0, 3.0),
                      frame="world")


def test_cost_model_presets():
    assert CostModel() == CostModel.thesis()
    t = CostModel.thesis()
    assert (t.alpha, t.beta, t.corner_cutting, t.allow_unknown) == (1 / 25, 5.0, False, False)
    u = CostModel.uniform(corner_cutting=True)
    assert (u.alpha, u.beta, u.corner_cutting) == (0.0, 0.0, True)
    assert CostModel.preset("uniform") == CostModel.uniform()
    assert CostModel(alpha=1, beta=2).alpha == 1.0
