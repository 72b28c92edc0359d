"""Rasterising layouts to occupancy grids and costmaps, against a slow reference."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import ndimage
from warehouse_reference import rasterize_by_centres

import planners
from warehouses import Layout, Shelf, ShelfKind, generate
from warehouses.raster import grid_shape, rasterize, shelf_cells


def test_thesis_grid_is_600_by_1000_with_a_wall() -> None:
    occ = generate("thesis").to_occupancy(0.05)
    assert occ.shape == (600, 1000) and occ.dtype == np.bool_
    assert occ[0].all() and occ[-1].all() and occ[:, 0].all() and occ[:, -1].all()
    assert not occ[1:-1, 1].any() and not occ[1, 1:-1].all()  # the wall is one cell thick
    assert not occ[1, 1:49].any()  # the west aisle at the dock wall is free
    assert generate("thesis").to_occupancy(0.1).shape == (300, 500)


@pytest.mark.parametrize("res", [0.05, 0.1, 0.03])
def test_shelves_cover_round_w_by_round_h_cells_give_or_take_one(res: float) -> None:
    for lay in (generate("thesis"), generate("random", seed=4)):
        for s in lay.shelves:
            rows, cols = shelf_cells(s, res)
            assert abs((cols.stop - cols.start) - round(s.w / res)) <= 1
            assert abs((rows.stop - rows.start) - round(s.h / res)) <= 1


def test_rows_grow_with_y_and_columns_with_x() -> None:
    s = Shelf(ShelfKind.OBJECT_AREA, 1.0, 3.0, 1.27, 0.88)  # near the top-left corner
    occ = Layout(10.0, 4.0, (s,)).to_occupancy(0.1)
    r, c = planners.world_to_cell(s.center, 0.1)
    assert occ[r, c] and r > 20 and c < 30
    x, y = planners.cell_to_world((r, c), 0.1)
    assert s.x <= x <= s.x1 and s.y <= y <= s.y1


@pytest.mark.parametrize("name,seed", [("thesis", None), ("open", None), ("corridors", None),
                                       ("random", 0), ("random", 1)])
def test_rasterize_matches_the_centre_in_shelf_reference(name: str, seed: int | None) -> None:
    lay = generate(name, seed=seed)
    res = 0.1
    ref, ambiguous = rasterize_by_centres(lay, res)
    occ = lay.to_occupancy(res)
    assert occ.shape == ref.shape
    differ = occ != ref
    assert not (differ & ~ambiguous).any()


@settings(max_examples=60, deadline=None)
@given(
    x=st.floats(0.0, 8.0), y=st.floats(0.0, 4.0), w=st.floats(0.01, 2.0), h=st.floats(0.01, 2.0),
    res=st.sampled_from([0.05, 0.1, 0.07, 0.25]),
)
def test_rasterize_property(x: float, y: float, w: float, h: float, res: float) -> None:
    lay = Layout(10.0, 6.0, (Shelf(ShelfKind.SMALL_SHELF, x, y, w, h),))
    ref, ambiguous = rasterize_by_centres(lay, res)
    assert not ((lay.to_occupancy(res) != ref) & ~ambiguous).any()


def test_touching_shelves_touch_on_the_grid_and_aisles_keep_their_width() -> None:
    a = Shelf(ShelfKind.LARGE_SHELF, 1.0, 1.0, 5.0, 2.14)
    b = Shelf(ShelfKind.LARGE_SHELF, 1.0, 3.14, 5.0, 2.14)  # back to back
    c = Shelf(ShelfKind.LARGE_SHELF, 1.0, 6.5, 5.0, 2.14)  # a 1.22 m aisle
    for res in (0.05, 0.1, 0.03, 0.07):
        occ = Layout(8.0, 10.0, (a, b, c)).to_occupancy(res)
        col = occ[:, shelf_cells(a, res)[1].start + 2]
        rows_a, rows_b, rows_c = (shelf_cells(s, res)[0] for s in (a, b, c))
        assert rows_a.stop == rows_b.start and col[rows_a.start : rows_b.stop].all()
        assert rows_c.start - rows_b.stop >= int(1.22 / res)


def test_bad_resolutions() -> None:
    lay = generate("open")
    for bad in (0, -0.1, float("nan"), float("inf"), "0.05", True):
        with pytest.raises(ValueError, match="resolution"):
            lay.to_occupancy(bad)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="too coarse"):
        lay.to_occupancy(10.0)
    assert grid_shape(50.0, 30.0, 0.05) == (600, 1000)


def test_to_costmap_uses_the_thesis_inflation() -> None:
    lay = generate("thesis")
    cm = lay.to_costmap(0.05, inflation_cells=5)
    assert isinstance(cm, planners.Costmap)
    assert cm.shape == (600, 1000) and cm.resolution == 0.05 and cm.origin == (0.0, 0.0)
    expected = planners.Costmap.from_occupancy(
        rasterize(lay, 0.05), resolution=0.05, inflation=planners.ThesisInflation(5)
    )
    assert np.array_equal(cm.costs, expected.costs)
    assert (cm.costs[lay.to_occupancy(0.05)] == planners.LETHAL).all()
    assert not (lay.to_costmap(0.05, 5).costs == planners.INSCRIBED).any()
    inscribed = lay.to_costmap(0.05, 5, inscribed_radius=0.3)
    d = ndimage.distance_transform_edt(~lay.to_occupancy(0.05)) * 0.05
    assert (inscribed.costs[(d > 0) & (d <= 0.3)] == planners.INSCRIBED).all()
    assert (inscribed.costs[d > 0.3 + 1e-9] < planners.INSCRIBED).all()
    with pytest.raises(ValueError, match="inflation radius"):
        lay.to_costmap(0.05, inflation_cells=2.5)  # type: ignore[arg-type]




def test_inflation_radius_is_the_deprecated_name_of_inflation_cells():
    lay = generate("open")
    want = lay.to_costmap(0.1, inflation_cells=4).costs
    with pytest.warns(DeprecationWarning, match="inflation_cells"):
        got = lay.to_costmap(0.1, inflation_radius=4).costs
    np.testing.assert_array_equal(got, want)
    given = lay.to_costmap(0.1, inflation=planners.ThesisInflation(4, 0.0)).costs
    np.testing.assert_array_equal(given, want)


def test_rasterising_knows_no_layout_class():
    """layout imports raster; raster imports nothing of layout (no import cycle)."""
    import ast
    from pathlib import Path

    import warehouses.raster as raster

    tree = ast.parse(Path(raster.__file__).read_text())
    imported = {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}
    assert "layout" not in imported and ".layout" not in imported
    assert not any(isinstance(n, ast.ImportFrom) and n.level and n.module == "layout"
                   for n in ast.walk(tree))
