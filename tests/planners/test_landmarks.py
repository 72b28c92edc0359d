"""Landmarks: selection strategies, exact tables, caching, save/load, corrupt files."""

from __future__ import annotations

import math
import zipfile

import numpy as np
import pytest
from reference import Reference

import planners
from planners import Costmap, CostModel, LandmarkError, Landmarks, ThesisInflation


@pytest.fixture(scope="module")
def rooms() -> Costmap:
    """60 x 80 map: random obstacles, inflation, walls in every corner, a sealed pocket."""
    rng = np.random.default_rng(7)
    occ = rng.random((60, 80)) < 0.15
    for r, c in [(0, 0), (0, 74), (54, 0), (54, 74)]:
        occ[r : r + 6, c : c + 6] = True
    occ[20:30, 30] = occ[20:30, 40] = occ[20, 30:41] = occ[29, 30:41] = True  # pocket
    occ[21:29, 31:40] = False
    return Costmap.from_occupancy(occ, inflation=ThesisInflation(radius=3))


def largest_component(ref: Reference) -> np.ndarray:
    labels = ref.component_labels()
    ok = np.array(ref.ok)
    counts = np.bincount(labels[ok])
    return ok & (labels == np.argmax(counts))


def test_thesis_strategy_on_an_open_map_is_corners_and_centre():
    cm = Costmap.from_occupancy(np.zeros((21, 31), bool))
    lm = Landmarks.build(cm, strategy="thesis")
    assert sorted(map(tuple, lm.cells.tolist())) == sorted(
        [(0, 0), (0, 30), (20, 0), (20, 30), (10, 15)])


@pytest.mark.parametrize("model", [CostModel.thesis(), CostModel.uniform(corner_cutting=True)])
def test_thesis_strategy_snaps_to_the_largest_region(rooms, model):
    ref = Reference(rooms, model)
    main = largest_component(ref)
    h, w = rooms.shape
    lm = Landmarks.build(rooms, model, strategy="thesis")
    cells = [tuple(c) for c in lm.cells.tolist()]
    assert 1 <= len(cells) <= 5 and len(set(cells)) == len(cells)
    cand = np.argwhere(main)
    want = []
    for r, c in [(0, 0), (0, w - 1), (h - 1, 0), (h - 1, w - 1), (h // 2, w // 2)]:
        d2 = ((cand - (r, c)) ** 2).sum(axis=1)
        nearest = {tuple(x) for x in cand[d2 == d2.min()].tolist()}
        hit = [x for x in cells if x in nearest]
        assert hit, f"no landmark among the nearest main-region cells to {(r, c)}: {nearest}"
        want.append(hit[0])
    assert set(cells) == set(want)


@pytest.mark.parametrize("strategy", ["sectors", "farthest", "coverage"])
@pytest.mark.parametrize("count", [1, 4, 16, 32])
def test_spread_strategies(rooms, strategy, count):
    model = CostModel.thesis()
    ref = Reference(rooms, model)
    main = largest_component(ref)
    lm = Landmarks.build(rooms, model, count=count, strategy=strategy)
    cells = [tuple(c) for c in lm.cells.tolist()]
    assert len(cells) == count and len(set(cells)) == count
    assert all(main[c] for c in cells), "landmarks outside the largest region"
    assert lm.strategy == strategy and lm.count == count
    assert lm.table.shape == (rooms.costs.size, count) and lm.table.dtype == np.float64
    assert lm.nbytes == 8 * rooms.costs.size * count
    assert not lm.table.flags.writeable
    want = ref.costs_from(cells).reshape(count, -1).T
    np.testing.assert_array_equal(np.isinf(lm.table), np.isinf(want))
    fin = np.isfinite(want)
    np.testing.assert_allclose(lm.table[fin], want[fin], rtol=1e-12)


def test_count_larger_than_the_region():
    occ = np.ones((5, 5), bool)
    occ[2, 1:4] = False
    cm = Costmap.from_occupancy(occ, inflation=ThesisInflation(radius=0))
    for strategy in ("sectors", "farthest", "coverage"):
        lm = Landmarks.build(cm, count=16, strategy=strategy)
        assert 1 <= lm.count <= 3
        r = planners.mlb_astar(cm, (2, 1), (2, 3), landmarks=lm)
        assert r.cost == pytest.approx(2.0)


def test_landmarks_in_a_region_away_from_the_query(rooms):
    # only pocket landmarks, queries outside the pocket (and inside it)
    model = CostModel.thesis()
    lm = Landmarks.build(rooms, model, cells=[(22, 33), (27, 38)])
    ref = Reference(rooms, model)
    free = ref.passable_cells()
    rng = np.random.default_rng(3)
    pairs = [(free[i], free[j]) for i, j in rng.integers(0, len(free), size=(20, 2))]
    pairs += [((22, 33), (25, 36)), ((21, 31), (28, 39))]
    dist = ref.costs_from([s for s, _ in pairs])
    for k, (s, g) in enumerate(pairs):
        if math.isinf(dist[k][g]):
            with pytest.raises(planners.NoPathError):
                planners.mlb_astar(rooms, s, g, landmarks=lm)
        else:
            r = planners.mlb_astar(rooms, s, g, landmarks=lm)
            assert r.cost == pytest.approx(float(dist[k][g]), rel=1e-9)


def test_default_landmarks_are_built_once_per_costmap():
    rng = np.random.default_rng(11)
    cm = Costmap.from_occupancy(rng.random((300, 300)) < 0.1)
    first = planners.mlb_astar(cm, (1, 1), (298, 298), cost_model="uniform")
    again = planners.mlb_astar(cm, (298, 1), (1, 298), cost_model="uniform")
    assert first.preprocessing_seconds > 0
    assert again.preprocessing_seconds < 0.1 * first.preprocessing_seconds


def _roundtrip(rooms, tmp_path, model, **build):
    if build.get("cells") == "two free cells":
        free = Reference(rooms, model).passable_cells()
        build["cells"] = [free[0], free[len(free) // 2]]
    lm = Landmarks.build(rooms, model, **build)
    path = lm.save(tmp_path / "lm")
    assert path.suffix == ".npz" and path.exists()
    back = Landmarks.load(path, rooms, model)
    return lm, back


@pytest.mark.parametrize(
    "model,build",
    [
        (CostModel.thesis(), {"count": 8}),
        (CostModel.uniform(corner_cutting=True), {"strategy": "thesis"}),
        (CostModel(alpha=0.1, beta=1.5, allow_unknown=True, unknown_cost=30),
         {"cells": "two free cells"}),
    ],
)
def test_save_load_round_trip(rooms, tmp_path, model, build):
    lm, back = _roundtrip(rooms, tmp_path, model, **build)
    np.testing.assert_array_equal(back.cells, lm.cells)
    np.testing.assert_array_equal(back.table, lm.table)
    assert back.strategy == lm.strategy and back.shape == lm.shape and back.model == model
    assert back.fingerprint == lm.fingerprint
    ref = Reference(rooms, model)
    free = ref.passable_cells()
    rng = np.random.default_rng(5)
    pairs = [(free[i], free[j]) for i, j in rng.integers(0, len(free), size=(15, 2))]
    dist = ref.costs_from([s for s, _ in pairs])
    for k, (s, g) in enumerate(pairs):
        if math.isinf(dist[k][g]):
            continue
        a = planners.mlb_astar(rooms, s, g, cost_model=model, landmarks=lm)
        b = planners.mlb_astar(rooms, s, g, cost_model=model, landmarks=back)
        assert a.cost == b.cost
        assert b.cost == pytest.approx(float(dist[k][g]), rel=1e-9)


def test_load_checks_costmap_and_model(rooms, tmp_path):
    path = Landmarks.build(rooms, CostModel.thesis(), count=4).save(tmp_path / "lm.npz")
    with pytest.raises(LandmarkError, match="built for"):
        Landmarks.load(path, rooms, CostModel.uniform())
    costs = rooms.costs.copy()
    costs[0, 10] = 254
    with pytest.raises(LandmarkError, match="costs"):
        Landmarks.load(path, Costmap(costs), CostModel.thesis())
    with pytest.raises(LandmarkError, match="grid"):
        Landmarks.load(path, Costmap(np.zeros((10, 10), np.uint8)), CostModel.thesis())


def _corruptions(good: bytes, tmp_path):
    """(name, file) pairs of damaged landmark files."""
    out = {}

    def put(name, data):
        p = tmp_path / f"{name}.npz"
        p.write_bytes(data)
        out[name] = p

    put("empty", b"")
    put("random bytes", np.random.default_rng(0).bytes(5000))
    put("text", b"these are not the landmarks you are looking for\n")
    put("truncated half", good[: len(good) // 2])
    put("truncated tail", good[:-30])
    flipped = bytearray(good)
    mid = len(flipped) // 2
    flipped[mid : mid + 16] = bytes(b ^ 0xFF for b in flipped[mid : mid + 16])
    put("bit flips", bytes(flipped))
    return out


def test_corrupt_files_raise_landmark_error(rooms, tmp_path):
    path = Landmarks.build(rooms, count=4).save(tmp_path / "good.npz")
    failures = []
    for name, p in _corruptions(path.read_bytes(), tmp_path).items():
        try:
            Landmarks.load(p, rooms)
        except LandmarkError as e:
            if str(p) not in str(e):
                failures.append(f"{name}: message does not name the file: {e}")
        except Exception as e:
            failures.append(f"{name}: {type(e).__module__}.{type(e).__name__}: {e}")
        else:
            failures.append(f"{name}: loaded without error")
    assert not failures, "corrupt landmark files not reported as LandmarkError:\n  " + "\n  ".join(
        failures)


def _rewrite(src, dst, **changes):
    with np.load(src) as z:
        items = {k: z[k] for k in z.files}
    for k, v in changes.items():
        if v is None:
            items.pop(k)
        else:
            items[k] = v
    np.savez(dst, **items)
    return dst


@pytest.mark.parametrize(
    "change",
    [
        {"table": None},
        {"version": np.array(99)},
        {"table": np.zeros((10, 4))},
        {"model": np.array([1.0])},
        {"fingerprint": np.array("0" * 32)},
    ],
    ids=["missing table", "version 99", "table shape", "model field", "fingerprint"],
)
def test_inconsistent_files_raise_landmark_error(rooms, tmp_path, change):
    good = Landmarks.build(rooms, count=4).save(tmp_path / "good.npz")
    bad = _rewrite(good, tmp_path / "bad.npz", **change)
    with pytest.raises(LandmarkError):
        Landmarks.load(bad, rooms)


def test_missing_file_raises_landmark_error(rooms, tmp_path):
    with pytest.raises(LandmarkError, match="nothing"):
        Landmarks.load(tmp_path / "nothing.npz", rooms)
    with pytest.raises(LandmarkError):
        Landmarks.load(tmp_path, rooms)  # a directory


def test_saved_file_is_a_plain_npz(rooms, tmp_path):
    path = Landmarks.build(rooms, count=2).save(tmp_path / "x.npz")
    assert zipfile.is_zipfile(path)
    assert not list(tmp_path.glob("*.tmp*")), "temporary file left behind"


def test_cached_graph_and_tables_go_with_their_costmap():
    import gc
    import weakref

    from planners import _graph

    cm = Costmap.from_occupancy(np.zeros((30, 40), bool))
    planners.mlb_astar(cm, (1, 1), (28, 38))
    assert cm in _graph._CACHE
    ref = weakref.ref(cm)
    del cm
    gc.collect()
    assert ref() is None, "the planner cache keeps the costmap alive"


def racks(rows: int = 180, cols: int = 300) -> Costmap:
    """Racks running almost wall to wall: each aisle is open only at its two ends."""
    occ = np.zeros((rows, cols), bool)
    for r in range(20, rows - 10, 25):
        occ[r : r + 8, 12 : cols - 12] = True
    return Costmap.from_occupancy(occ, inflation=ThesisInflation(radius=2))


def test_coverage_keeps_the_sectors_and_adds_cover():
    cm = racks()
    cov = Landmarks.build(cm, count=24, strategy="coverage")
    sec = Landmarks.build(cm, count=16, strategy="sectors")
    assert cov.count == 24 and cov.strategy == "coverage"
    np.testing.assert_array_equal(cov.cells[:16], sec.cells)
    again = Landmarks.build(cm, count=24, strategy="coverage")
    np.testing.assert_array_equal(again.cells, cov.cells)  # seeded: the same cells each build


def test_coverage_bounds_aisle_to_aisle_queries_better_than_sectors():
    # Between two aisles the path runs to an aisle end and back: boundary (sector)
    # landmarks bound that poorly, landmarks inside the aisles well.
    cm = racks()
    model = CostModel.thesis()
    rng = np.random.default_rng(5)
    free = np.argwhere(cm.costs == 0)
    pairs = [(tuple(free[i]), tuple(free[j])) for i, j in rng.integers(0, len(free), (40, 2))]
    ref = [planners.dijkstra(cm, s, g, cost_model=model).cost for s, g in pairs]
    per_cell = {}
    for strategy in ("sectors", "coverage"):  # the same count: 24 (coverage: 16 + 8)
        lm = Landmarks.build(cm, model, count=24, strategy=strategy)
        results = [planners.mlb_astar(cm, s, g, cost_model=model, landmarks=lm)
                   for s, g in pairs]
        np.testing.assert_allclose([r.cost for r in results], ref, rtol=1e-9)
        per_cell[strategy] = np.array([r.expansions / len(r.path) for r in results])
    # measured: 180 against 396 in sum, medians 1.9 against 5.4
    assert per_cell["coverage"].sum() < 0.7 * per_cell["sectors"].sum(), per_cell
    assert np.median(per_cell["coverage"]) < np.median(per_cell["sectors"]), per_cell
