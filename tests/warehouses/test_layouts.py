"""Layouts: the dataclasses, generate(), the thesis warehouse's facts, the random family."""

from __future__ import annotations

import dataclasses
import itertools
import math

import numpy as np
import pytest
from warehouse_reference import rect_gap, rect_overlap

import warehouses
from warehouses import Layout, Place, PlaceKind, Shelf, ShelfKind, generate

NAMES = ("thesis", "open", "corridors", "random")
SIZES = {
    ShelfKind.LARGE_SHELF: (2.14, 17.74),
    ShelfKind.SMALL_SHELF: (0.68, 3.90),
    ShelfKind.OBJECT_AREA: (0.88, 1.27),
}


def _sorted_size(s: Shelf) -> tuple[float, float]:
    a, b = sorted((s.w, s.h))
    return (round(a, 6), round(b, 6))


def _gaps_ok(lay: Layout, min_gap: float) -> list[str]:
    """Problems: overlapping shelves, or gaps (between shelves, or shelf and wall) that are
    neither 0 (touching) nor at least ``min_gap`` metres (an aisle). Vectorised; the
    scalar ``rect_gap`` / ``rect_overlap`` of the reference module check it below."""
    if not lay.shelves:
        return []
    b = np.array([(s.x, s.x1, s.y, s.y1) for s in lay.shelves])
    x0, x1, y0, y1 = (b[:, i] for i in range(4))
    dx = np.maximum(np.maximum(x0[None, :] - x1[:, None], x0[:, None] - x1[None, :]), 0)
    dy = np.maximum(np.maximum(y0[None, :] - y1[:, None], y0[:, None] - y1[None, :]), 0)
    gap = np.hypot(dx, dy)
    ox = np.minimum(x1[:, None], x1[None, :]) - np.maximum(x0[:, None], x0[None, :])
    oy = np.minimum(y1[:, None], y1[None, :]) - np.maximum(y0[:, None], y0[None, :])
    overlap = np.maximum(ox, 0) * np.maximum(oy, 0)
    np.fill_diagonal(gap, 0.0)
    np.fill_diagonal(overlap, 0.0)
    bad = []
    for i, j in np.argwhere(overlap > 1e-9):
        bad.append(f"overlap {lay.shelves[i]} {lay.shelves[j]}")
    for i, j in np.argwhere((gap > 1e-9) & (gap < min_gap - 1e-9)):
        bad.append(f"gap {gap[i, j]:.3f} m between {lay.shelves[i]} and {lay.shelves[j]}")
    wall = np.stack([x0, y0, lay.width - x1, lay.height - y1], axis=1)
    for i, _ in np.argwhere((wall > 1e-9) & (wall < min_gap - 1e-9)):
        bad.append(f"gap between {lay.shelves[i]} and a wall")
    return bad


def test_vectorised_gap_check_matches_the_reference() -> None:
    for seed in range(5):
        lay = generate("random", seed=seed)
        for a, b in itertools.combinations(lay.shelves, 2):
            assert rect_overlap(a, b) < 1e-9
            g = rect_gap(a, b)
            assert g < 1e-9 or g >= 1.2 - 1e-9
    shelves = (
        Shelf(ShelfKind.OBJECT_AREA, 1, 1, 1.27, 0.88),
        Shelf(ShelfKind.OBJECT_AREA, 2.5, 1, 1.27, 0.88),  # 0.23 m from the first
        Shelf(ShelfKind.OBJECT_AREA, 3.0, 1.5, 1.27, 0.88),  # overlaps the second
    )
    bad = _gaps_ok(Layout(10, 10, shelves), 1.2)
    assert any("overlap" in b for b in bad) and any("gap 0.230" in b for b in bad)
    assert any("wall" in b for b in bad)  # 1 m from the west wall


# -- generate() ------------------------------------------------------------------------


def test_names_are_the_four_layouts() -> None:
    assert warehouses.LAYOUT_NAMES == NAMES


@pytest.mark.parametrize("name", NAMES)
def test_generate_is_pure_and_deterministic(name: str) -> None:
    a, b = generate(name, seed=3), generate(name, seed=3)
    assert a == b and hash(a) == hash(b)
    assert a.name == name
    g1, g2 = np.random.default_rng(5), np.random.default_rng(5)
    assert generate(name, seed=g1) == generate(name, seed=g2)


def test_random_layouts_vary_with_the_seed() -> None:
    layouts = {generate("random", seed=s) for s in range(20)}
    assert len(layouts) == 20
    counts = {len(lay.shelves) for lay in layouts}
    assert len(counts) > 5


def test_unknown_name_lists_the_names() -> None:
    with pytest.raises(ValueError, match="thesis, open, corridors, random"):
        generate("warehouse")
    with pytest.raises(ValueError, match="known layouts"):
        generate(["thesis"])  # type: ignore[arg-type]


def test_unknown_and_bad_params() -> None:
    with pytest.raises(ValueError, match=r"unknown parameter.*width"):
        generate("thesis", width=10)
    with pytest.raises(ValueError, match=r"unknown parameter\(s\) \['rows'\]"):
        generate("random", rows=3)
    with pytest.raises(ValueError, match="width"):
        generate("random", seed=0, width=5.0)
    with pytest.raises(ValueError, match="aisle_range"):
        generate("random", seed=0, aisle_range=(3.0, 1.5))
    with pytest.raises(ValueError, match="aisle_range"):
        generate("random", seed=0, aisle_range=1.5)
    with pytest.raises(ValueError, match="seed"):
        generate("random", seed=-1)
    with pytest.raises(ValueError, match="seed"):
        generate("random", seed="7")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="seed"):
        generate("random", seed=True)


def test_random_params_are_honoured() -> None:
    lay = generate("random", seed=1, width=80.0, height=40.0, aisle_range=(2.0, 2.5))
    assert (lay.width, lay.height) == (80.0, 40.0)
    assert not _gaps_ok(lay, 2.0)
    assert lay.to_occupancy(0.1).shape == (400, 800)


# -- every layout ----------------------------------------------------------------------


@pytest.mark.parametrize("name", NAMES)
def test_every_layout_has_queries_places_and_nominal_shelves(name: str) -> None:
    lay = generate(name, seed=11)
    assert {"long", "medium", "short"} <= set(lay.queries)
    kinds = {p.kind for p in lay.places}
    assert kinds == set(PlaceKind)
    for s in lay.shelves:
        if s.kind is ShelfKind.LARGE_SHELF and name == "random":
            assert round(min(s.w, s.h), 6) == 2.14 and max(s.w, s.h) <= 17.74 + 1e-9
        else:
            assert _sorted_size(s) == SIZES[s.kind], s
    # the queries: long > medium > short (straight-line lengths are not the path lengths,
    # but a "long" test is not shorter than a "short" one)
    length = {k: math.dist(*q) for k, q in lay.queries.items()}
    assert length["long"] > length["short"]


@pytest.mark.parametrize("name", ("thesis", "open", "corridors"))
def test_fixed_layouts_ignore_the_seed(name: str) -> None:
    assert generate(name, seed=1) == generate(name, seed=2) == generate(name)


@pytest.mark.parametrize("name", ("thesis", "open", "corridors"))
def test_fixed_layouts_have_no_pockets(name: str) -> None:
    assert not _gaps_ok(generate(name), 1.5 if name == "thesis" else 1.2)


def test_random_layouts_have_no_pockets_over_1000_seeds() -> None:
    """Every gap is 0 (touching) or an aisle of >= 1.2 m: no pocket a robot cannot leave,
    whatever the resolution. Also: shelves never overlap."""
    for seed in range(1000):
        lay = generate("random", seed=seed)
        bad = _gaps_ok(lay, 1.2)
        assert not bad, (seed, bad[:3])


# -- the thesis warehouse ----------------------------------------------------------------


def test_thesis_floor_and_shelves() -> None:
    lay = generate("thesis")
    assert (lay.width, lay.height) == (50.0, 30.0)
    assert lay.area == 1500.0
    racks = lay.shelves_of(ShelfKind.LARGE_SHELF)
    assert len(racks) == 12
    for r in racks:  # long side along the 50 m side
        assert (r.w, r.h) == (17.74, 2.14)
        assert math.isclose(r.area, 38.02, abs_tol=0.07)  # the thesis's figure, rounded
    assert len(lay.shelves_of(ShelfKind.SMALL_SHELF)) == 11
    assert len(lay.shelves_of(ShelfKind.OBJECT_AREA)) == 13
    for s in lay.shelves_of(ShelfKind.SMALL_SHELF):
        assert math.isclose(s.area, 2.66, abs_tol=0.01)
    for s in lay.shelves_of(ShelfKind.OBJECT_AREA):
        assert math.isclose(s.area, 1.12, abs_tol=0.01)


def test_thesis_racks_stand_in_parallel_rows_with_aisles_and_a_cross_aisle() -> None:
    lay = generate("thesis")
    racks = lay.shelves_of(ShelfKind.LARGE_SHELF)
    xs = sorted({r.x for r in racks})
    assert len(xs) == 2  # two blocks
    cross = xs[1] - (xs[0] + 17.74)
    assert cross >= 1.5
    ys = sorted({r.y for r in racks})
    # between two rack rows either they touch (back to back) or there is an aisle >= 1.5 m
    for lo, hi in itertools.pairwise(ys):
        gap = hi - (lo + 2.14)
        assert math.isclose(gap, 0.0, abs_tol=1e-9) or gap >= 1.5
    aisles = [hi - (lo + 2.14) for lo, hi in itertools.pairwise(ys) if hi - (lo + 2.14) > 1e-9]
    assert len(aisles) == 3
    # every rack has a clear aisle on its west and east ends (side aisle, cross aisle)
    assert min(xs) >= 1.5 and 50.0 - (max(xs) + 17.74) >= 1.5


def test_thesis_places() -> None:
    lay = generate("thesis")
    docks = lay.places_of(PlaceKind.DOCK)
    assert len(docks) == 6 and len({d.y for d in docks}) == 1 and docks[0].y < 2.0  # one wall
    assert len(lay.places_of(PlaceKind.PICK_STATION)) == 3
    assert len(lay.places_of(PlaceKind.CHARGER)) == 4
    assert lay.place("dock_1").xy == lay.queries["long"][0]
    with pytest.raises(KeyError, match="dock_1"):
        lay.place("dock_99")


# -- the dataclasses ---------------------------------------------------------------------


def test_dataclasses_are_frozen_and_validated() -> None:
    lay = generate("thesis")
    with pytest.raises(dataclasses.FrozenInstanceError):
        lay.width = 3.0  # type: ignore[misc]
    with pytest.raises(TypeError):
        lay.queries["long"] = ((0, 0), (1, 1))  # type: ignore[index]
    with pytest.raises(dataclasses.FrozenInstanceError):
        lay.shelves[0].x = 0.0  # type: ignore[misc]
    with pytest.raises(ValueError, match="size must be > 0"):
        Shelf(ShelfKind.SMALL_SHELF, 0, 0, 0.0, 1.0)
    with pytest.raises(ValueError, match="ShelfKind"):
        Shelf("rack", 0, 0, 1.0, 1.0)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="finite"):
        Shelf(ShelfKind.SMALL_SHELF, math.nan, 0, 1.0, 1.0)
    with pytest.raises(ValueError, match="PlaceKind"):
        Place("a", "dock", 1, 1)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="non-empty"):
        Place("", PlaceKind.DOCK, 1, 1)
    with pytest.raises(ValueError, match="inside"):
        Layout(10, 10, shelves=(Shelf(ShelfKind.SMALL_SHELF, 8, 0, 3.9, 0.68),))
    with pytest.raises(ValueError, match="inside"):
        Layout(10, 10, places=(Place("p", PlaceKind.DOCK, 11, 1),))
    with pytest.raises(ValueError, match="twice"):
        Layout(10, 10, places=(Place("p", PlaceKind.DOCK, 1, 1), Place("p", PlaceKind.DOCK, 2, 1)))
    with pytest.raises(ValueError, match="query"):
        Layout(10, 10, queries={"q": ((1, 1), (20, 1))})
    with pytest.raises(ValueError, match="query"):
        Layout(10, 10, queries={"q": (1, 1)})
    with pytest.raises(ValueError, match="> 0"):
        Layout(0, 10)


def test_custom_layout_and_lookups() -> None:
    s = Shelf(ShelfKind.OBJECT_AREA, 2, 2, 1.27, 0.88)
    lay = Layout(6.0, 5.0, (s,), (Place("c", PlaceKind.CHARGER, 1, 1),), {"q": ((1, 1), (5, 4))})
    assert lay.name == "custom"
    assert lay.shelves_of(ShelfKind.OBJECT_AREA) == (s,)
    assert lay.places_of(PlaceKind.DOCK) == ()
    assert s.center == (2 + 1.27 / 2, 2 + 0.44)
    assert lay.grid_shape(0.5) == (10, 12)


def test_layouts_and_maps_pickle() -> None:
    import pickle

    lay = generate("random", seed=9)
    back = pickle.loads(pickle.dumps(lay))
    assert back == lay and hash(back) == hash(lay)
    assert isinstance(back.queries["long"], tuple)
    with pytest.raises(TypeError):
        back.queries["x"] = ((0, 0), (1, 1))  # type: ignore[index]
    m = warehouses.RosMap(np.eye(3, dtype=bool), np.zeros((3, 3), bool), 0.1, (1.0, 2.0, 0.0))
    m2 = pickle.loads(pickle.dumps(m))
    assert np.array_equal(m2.occupancy, m.occupancy) and m2.origin == m.origin
    assert not m2.occupancy.flags.writeable
