"""sample_start_goal: free cells only, far enough apart, one region, uniform, fast, cached."""

from __future__ import annotations

import gc

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import ndimage

import planners
from warehouses import free_regions, generate, sample_start_goal
from warehouses import sampling as sampling_module


@pytest.fixture(scope="module")
def thesis_costmap() -> planners.Costmap:
    return generate("thesis").to_costmap(0.05, 5, 0.3)


def _check(cm: planners.Costmap, s: np.ndarray, g: np.ndarray, dmin: float) -> None:
    assert s.shape == g.shape == (2,) and s.dtype == g.dtype == np.float64
    labels, _ = ndimage.label(cm.costs < planners.INSCRIBED)
    rs, cs = cm.world_to_cell(s)
    rg, cg = cm.world_to_cell(g)
    assert cm.costs[rs, cs] == 0 and cm.costs[rg, cg] == 0
    assert labels[rs, cs] == labels[rg, cg] != 0
    assert np.hypot(*(g - s)) >= dmin - 1e-9
    # cell centres exactly
    assert np.allclose(cm.cell_to_world((rs, cs)), s) and np.allclose(cm.cell_to_world((rg, cg)), g)


def test_samples_are_free_far_and_connected(thesis_costmap: planners.Costmap) -> None:
    rng = np.random.default_rng(0)
    for dmin in (0.0, 1.0, 10.0, 30.0, 50.0):
        for _ in range(50):
            s, g = sample_start_goal(thesis_costmap, rng, dmin)
            _check(thesis_costmap, s, g, dmin)


def test_same_generator_state_same_samples(thesis_costmap: planners.Costmap) -> None:
    a = [sample_start_goal(thesis_costmap, np.random.default_rng(7), 5.0) for _ in range(3)]
    b = [sample_start_goal(thesis_costmap, np.random.default_rng(7), 5.0) for _ in range(3)]
    for (s1, g1), (s2, g2) in zip(a, b, strict=True):
        assert np.array_equal(s1, s2) and np.array_equal(g1, g2)


def test_never_in_the_inflated_band_on_random_layouts() -> None:
    rng = np.random.default_rng(1)
    for seed in range(10):
        cm = generate("random", seed=seed).to_costmap(0.1)
        for _ in range(20):
            s, g = sample_start_goal(cm, rng, 8.0)
            _check(cm, s, g, 8.0)


def _two_rooms() -> planners.Costmap:
    occ = np.ones((40, 80), bool)
    occ[1:39, 1:60] = False  # big room
    occ[1:11, 62:79] = False  # small room, walled off
    inflation = planners.ThesisInflation(2)
    return planners.Costmap.from_occupancy(occ, resolution=0.1, inflation=inflation)


def test_regions_and_min_distance_choose_the_room() -> None:
    cm = _two_rooms()
    labels, n_free = free_regions(cm)
    assert labels.max() == 2 and sorted(n_free.tolist()) == [0, 13 * 6, 55 * 34]
    rng = np.random.default_rng(2)
    rooms = set()
    for _ in range(300):
        s, g = sample_start_goal(cm, rng, 0.0)
        _check(cm, s, g, 0.0)
        rooms.add(int(labels[tuple(cm.world_to_cell(s))]))
    assert rooms == {1, 2}
    # the small room spans sqrt(1.2^2 + 0.5^2) = 1.3 m of free cells: 2 m excludes it
    for _ in range(200):
        s, g = sample_start_goal(cm, rng, 2.0)
        assert labels[tuple(cm.world_to_cell(s))] == labels[tuple(cm.world_to_cell(g))]
        assert cm.world_to_cell(s)[1] < 60


def test_starts_are_uniform_over_free_cells() -> None:
    occ = np.zeros((12, 12), bool)
    cm = planners.Costmap.from_occupancy(occ, resolution=1.0)  # no obstacle: all free
    rng = np.random.default_rng(3)
    counts = np.zeros(144)
    n = 14400
    for _ in range(n):
        s, _ = sample_start_goal(cm, rng, 0.0)
        r, c = cm.world_to_cell(s)
        counts[r * 12 + c] += 1
    chi2 = ((counts - n / 144) ** 2 / (n / 144)).sum()
    assert chi2 < 220  # 143 degrees of freedom: p < 1e-4 above ~210..220


def test_a_corridor_where_only_the_ends_are_far_enough() -> None:
    occ = np.ones((5, 203), bool)
    occ[1:4, 1:202] = False
    inflation = planners.ThesisInflation(0)
    cm = planners.Costmap.from_occupancy(occ, resolution=0.05, inflation=inflation)
    span = 200 * 0.05  # first to last free cell centre: 10 m
    rng = np.random.default_rng(4)
    for _ in range(20):
        s, g = sample_start_goal(cm, rng, span)
        _check(cm, s, g, span)
        assert {round(s[0], 3), round(g[0], 3)} == {0.075, 10.075}
    with pytest.raises(ValueError, match="apart"):
        sample_start_goal(cm, rng, span + 0.3)


def test_impossible_requests_and_bad_arguments(thesis_costmap: planners.Costmap) -> None:
    rng = np.random.default_rng(5)
    with pytest.raises(ValueError, match=r"60\.0 m apart"):
        sample_start_goal(thesis_costmap, rng, 60.0)
    blocked = planners.Costmap.from_occupancy(np.ones((5, 5), bool))
    with pytest.raises(ValueError, match="no free"):
        sample_start_goal(blocked, rng, 0.0)
    band_only = planners.Costmap.from_occupancy(np.eye(6, dtype=bool))
    with pytest.raises(ValueError, match="no free"):
        sample_start_goal(band_only, rng, 0.0)
    for bad in (-1.0, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="min_distance"):
            sample_start_goal(thesis_costmap, rng, bad)
    with pytest.raises(ValueError, match="min_distance"):
        sample_start_goal(thesis_costmap, rng, "3")  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="Generator"):
        sample_start_goal(thesis_costmap, 0, 1.0)  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="Costmap"):
        sample_start_goal(np.zeros((4, 4), np.uint8), rng, 1.0)  # type: ignore[arg-type]


def test_the_cache_is_per_costmap_and_weak() -> None:
    cm = generate("open").to_costmap(0.1)
    sample_start_goal(cm, np.random.default_rng(0), 1.0)
    assert cm in sampling_module._CACHE
    n = len(sampling_module._CACHE)
    del cm
    gc.collect()
    assert len(sampling_module._CACHE) == n - 1


def test_regions_are_labelled_once_per_costmap(thesis_costmap: planners.Costmap,
                                               monkeypatch) -> None:
    """Later calls reuse the cached labelling (the speed itself is in benchmarks/)."""
    rng = np.random.default_rng(6)
    sample_start_goal(thesis_costmap, rng, 5.0)

    def no_rebuild(cm):
        raise AssertionError("the free space was labelled again")

    monkeypatch.setattr(sampling_module, "_build", no_rebuild)
    for _ in range(50):
        _check(thesis_costmap, *sample_start_goal(thesis_costmap, rng, 5.0), 5.0)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), p=st.floats(0.0, 0.4), dmin=st.floats(0.0, 3.0))
def test_property_random_grids(seed: int, p: float, dmin: float) -> None:
    grid_rng = np.random.default_rng(seed)
    occ = grid_rng.random((30, 40)) < p
    cm = planners.Costmap.from_occupancy(occ, resolution=0.1, inflation=planners.ThesisInflation(1))
    try:
        s, g = sample_start_goal(cm, grid_rng, dmin)
    except ValueError:
        # then truly no two free cells of one region are dmin apart
        labels, _ = ndimage.label(cm.costs < planners.INSCRIBED)
        free = np.argwhere(cm.costs == 0)
        for k in np.unique(labels[tuple(free.T)]) if free.size else []:
            pts = free[labels[tuple(free.T)] == k] * 0.1
            d = np.sqrt(((pts[:, None] - pts[None]) ** 2).sum(-1))
            assert d.max() < dmin
        return
    _check(cm, s, g, dmin)
