"""The cost-field kernel of the landmark tables (Dial's bucket queue) against scipy's
Dijkstra, the farthest-point selection it drives, and float32 tables as lower bounds."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from random_problems import Problem, problems
from reference import Reference
from scipy.sparse.csgraph import dijkstra as scipy_dijkstra
from test_planners_exact import run_all

import planners
import warehouses
from planners import Costmap, CostModel, LandmarkError, Landmarks, ThesisInflation, _graph
from planners.landmarks import _snap, table_scale

SETTINGS = settings(max_examples=60, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])


def _scipy_field(costmap: Costmap, model: CostModel, sources: list[int]) -> np.ndarray:
    """scipy's Dijkstra from the nearest of ``sources`` on the package's own graph."""
    return scipy_dijkstra(planners.to_csgraph(costmap, model), indices=sources,
                          min_only=True)


@SETTINGS
@given(problems(max_pairs=3))
def test_field_is_scipys_to_the_last_bit(p: Problem):
    """Same graph, same edge weights: the bucket queue settles each cell at the same
    floating-point minimum as scipy's heap (not merely close), one source or several."""
    graph = _graph.graph_for(p.costmap, p.model)
    w = p.costmap.shape[1]
    flat = sorted({s[0] * w + s[1] for s, _ in p.pairs})
    for sources in ([flat[0]], flat):
        got = _graph.cost_field(graph, np.array(sources, np.int64))
        want = _scipy_field(p.costmap, p.model, sources)
        assert np.array_equal(got, want), f"differs at {np.flatnonzero(got != want)[:5]}"
    # and the independent reference graph agrees (its weights are written from the rules)
    ref = p.ref.costs_from([divmod(flat[0], w)])[0].ravel()
    got = _graph.cost_field(graph, np.array(flat[:1], np.int64))
    assert np.array_equal(np.isinf(got), np.isinf(ref))
    fin = np.isfinite(ref)
    np.testing.assert_allclose(got[fin], ref[fin], rtol=1e-13, atol=0)


def test_queue_that_fills_up_grows_and_the_field_is_unchanged():
    cm = Costmap.from_occupancy(np.random.default_rng(2).random((90, 120)) < 0.2,
                                inflation=ThesisInflation(radius=4))
    model = CostModel.thesis()
    graph = _graph.graph_for(cm, model)
    buf = _graph.FieldBuffers(graph)
    buf.grow(8)  # 8 queue entries: the field runs out of them many times over
    src = np.array([int(np.flatnonzero(graph.passable_flat)[0])], np.int64)
    got = _graph.cost_field(graph, src, buffers=buf)
    assert buf.entries.shape[0] > 16
    assert np.array_equal(got, _scipy_field(cm, model, [int(src[0])]))


def _movingai_maps(movingai_dir: Path) -> list[Path]:
    maps = sorted(movingai_dir.glob("*.map"))
    assert maps, f"no Moving AI maps in {movingai_dir}"
    return maps


@pytest.mark.parametrize("model", [CostModel.uniform(), CostModel.thesis()],
                         ids=["uniform", "thesis"])
def test_field_on_every_movingai_map(movingai_dir: Path, model: CostModel):
    """Every Moving AI map (uniform: their convention; the thesis model over the 5-cell
    inflation), fields from three sources each, to the last bit."""
    for path in _movingai_maps(movingai_dir):
        occ = warehouses.read_movingai_map(path)
        radius = 0 if model == CostModel.uniform() else 5
        cm = Costmap.from_occupancy(occ, inflation=ThesisInflation(radius=radius))
        graph = _graph.graph_for(cm, model)
        free = np.flatnonzero(graph.passable_flat)
        rng = np.random.default_rng(len(free))
        for s in rng.choice(free, size=3, replace=False):
            got = _graph.cost_field(graph, np.array([s], np.int64))
            want = _scipy_field(cm, model, [int(s)])
            assert np.array_equal(got, want), f"{path.name} from {divmod(int(s), cm.shape[1])}"


def _farthest_by_numpy(cm: Costmap, model: CostModel, centre: int, count: int) -> list[int]:
    """Farthest-point selection written with scipy's fields and numpy's argmax: from the
    centre, each next landmark the cell of largest finite cost to the nearest one so far
    (the centre counted), the lowest such cell on ties."""
    chosen: list[int] = []
    mind = _scipy_field(cm, model, [centre])
    while len(chosen) < count:
        m = np.where(np.isfinite(mind), mind, -1.0)
        cand = int(np.argmax(m))
        if m[cand] <= 0.0:
            break
        chosen.append(cand)
        np.minimum(mind, _scipy_field(cm, model, [cand]), out=mind)
    return chosen


@pytest.mark.parametrize("strategy,count", [("farthest", 12), ("hybrid", 24)])
def test_selection_on_the_fused_kernel_is_the_plain_one(strategy: str, count: int):
    """The build folds each field into the nearest-landmark costs inside the kernel and
    writes the table a block at a time on a second thread; the landmarks and the table
    are those of the plain loop (fields, numpy argmax, scipy's tables)."""
    cm = warehouses.generate("random", seed=3).to_costmap(0.1, 3)
    model = CostModel.thesis()
    graph = _graph.graph_for(cm, model)
    lm = Landmarks.build(cm, model, count=count, strategy=strategy, threads=2)
    w = cm.shape[1]
    flat = [int(r) * w + int(c) for r, c in lm.cells.tolist()]
    if strategy == "farthest":
        centre = _snap(graph, [(cm.shape[0] // 2, w // 2)])[0]
        assert flat == _farthest_by_numpy(cm, model, centre, count)
    else:
        sectors = Landmarks.build(cm, model, count=16, strategy="sectors")
        assert lm.cells[:16].tolist() == sectors.cells.tolist()
        mind = np.min(sectors.table, axis=1)
        for k in range(16, count):  # each next one farthest from all before it
            m = np.where(np.isfinite(mind), mind, -1.0)
            assert flat[k] == int(np.argmax(m))
            np.minimum(mind, lm.table[:, k], out=mind)
    for k in range(count):
        assert np.array_equal(lm.table[:, k], _scipy_field(cm, model, [flat[k]]))


def _edge_arrays(costmap: Costmap, model: CostModel) -> tuple[np.ndarray, ...]:
    g = planners.to_csgraph(costmap, model).tocoo()
    return g.row, g.col, g.data


@pytest.mark.parametrize("strategy", ["sectors", "farthest", "hybrid"])
def test_float32_tables_are_consistent_lower_bounds(strategy: str):
    """Each float32 column is at most its exact cost, at least its scale times it less one
    float32 step; and the bound the search computes from it in float32,
    |A_v - A_t|, is at most the true cost to t and drops by at most w(u, v) along every
    edge (consistent), for every target tried."""
    cm = warehouses.generate("random", seed=5).to_costmap(0.1, 3)
    model = CostModel.thesis()
    lm32 = Landmarks.build(cm, model, count=8, strategy=strategy, dtype="float32")
    lm64 = Landmarks.build(cm, model, count=8, strategy=strategy)
    assert lm32.table.dtype == np.float32 and lm32.nbytes == 4 * cm.costs.size * 8
    np.testing.assert_array_equal(lm32.cells, lm64.cells)
    exact = lm64.table
    fin = np.isfinite(exact)
    np.testing.assert_array_equal(np.isfinite(lm32.table), fin)
    t32 = lm32.table.astype(np.float64)
    assert (t32[fin] <= exact[fin]).all()
    for k in range(lm32.count):
        assert lm32.scale[k] == table_scale(exact[:, k]) < 1.0
        col = fin[:, k]
        low = lm32.scale[k] * exact[col, k] - np.spacing(np.float32(exact[col, k].max()))
        assert (t32[col, k] >= low).all()
    rows, cols, weights = _edge_arrays(cm, model)
    graph = _graph.graph_for(cm, model)
    free = np.flatnonzero(graph.passable_flat & np.isfinite(exact[:, 0]))
    for t in np.random.default_rng(1).choice(free, size=6, replace=False):
        h = np.max(np.abs(lm32.table - lm32.table[t]), axis=1).astype(np.float64)  # float32
        true = _scipy_field(cm, model, [int(t)])
        ok = np.isfinite(true)
        assert (h[ok] <= true[ok]).all(), "a float32 bound above the true cost"
        both = ok[rows] & ok[cols]
        drop = h[rows[both]] - h[cols[both]]
        assert (drop <= weights[both]).all(), "a float32 bound is not consistent"


@SETTINGS
@given(problems(max_pairs=3), st.sampled_from(["sectors", "farthest", "hybrid"]),
       st.integers(1, 24))
def test_mlb_astar_is_exact_with_float32_tables(p: Problem, strategy: str, count: int):
    lm = Landmarks.build(p.costmap, p.model, count=count, strategy=strategy, dtype="float32")
    assert lm.table.dtype == np.float32
    run_all(p, landmarks=lm)


def test_float32_tables_save_load_and_refuse_a_scale_near_1(tmp_path: Path):
    rng = np.random.default_rng(4)
    cm = Costmap.from_occupancy(rng.random((50, 70)) < 0.15, inflation=ThesisInflation(radius=3))
    model = CostModel.thesis()
    lm = Landmarks.build(cm, model, count=6, strategy="farthest", dtype="float32")
    back = Landmarks.load(lm.save(tmp_path / "f32"), cm, model)
    assert back.table.dtype == np.float32
    np.testing.assert_array_equal(back.table, lm.table)
    np.testing.assert_array_equal(back.scale, lm.scale)
    ref = Reference(cm, model)
    free = ref.passable_cells()
    s, g = free[0], free[-1]
    want = float(ref.costs_from([s])[0][g])
    assert math.isclose(planners.mlb_astar(cm, s, g, landmarks=back).cost, want, rel_tol=1e-9)
    # a float32 column at scale 1 is not rounded safely: refused on load
    bad = Landmarks(lm.cells, lm.table, scale=np.ones(lm.count), shape=lm.shape, model=model,
                    fingerprint=lm.fingerprint, strategy=lm.strategy)
    with pytest.raises(LandmarkError, match="too close to 1"):
        Landmarks.load(bad.save(tmp_path / "bad"), cm, model)
    with pytest.raises(LandmarkError, match="dtype"):
        Landmarks.build(cm, model, dtype="float16")
    with pytest.raises(LandmarkError, match="scale 1"):
        Landmarks(lm.cells, lm.table.astype(np.float64), scale=lm.scale, shape=lm.shape,
                  model=model, fingerprint=lm.fingerprint, strategy=lm.strategy)


def test_the_default_tables_fall_back_to_16_sectors_past_the_budget(
        monkeypatch: pytest.MonkeyPatch):
    """48 tables of a 200 x 300 map need 8 x 60,000 x (48 + 14) B = 28 MiB; with a budget
    of 20 MiB the default planner gets the 16 sectors (14 MiB), which fit (2 threads)."""
    cm = Costmap.from_occupancy(np.zeros((200, 300), bool))
    monkeypatch.setattr(Landmarks, "budget_bytes", 20 * 2**20)
    lm = planners.default_landmarks(cm)
    assert (lm.strategy, lm.count) == ("sectors", 16)
    r = planners.mlb_astar(cm, (5, 5), (195, 295))
    assert r.cost == pytest.approx(190 * math.sqrt(2) + 100)
    with pytest.raises(planners.LandmarkError, match="budget"):
        Landmarks.build(cm, count=48, strategy="hybrid")


def test_landmark_default_sets_the_tables_in_its_block_only():
    cm = Costmap.from_occupancy(np.zeros((40, 60), bool))
    outside = planners.default_landmarks(cm)
    with planners.landmark_default():
        inside = planners.default_landmarks(cm)
        r = planners.mlb_astar(cm, (1, 1), (38, 58))
        with planners.landmark_default("farthest", 5):
            assert planners.default_landmarks(cm).count == 5
    assert (outside.strategy, outside.count) == ("hybrid", 48)
    assert (inside.strategy, inside.count) == ("sectors", 16)
    assert planners.default_landmarks(cm) is outside
    assert r.cost == pytest.approx(37 * math.sqrt(2) + 20)
    with pytest.raises(ValueError, match="strategy"):
        with planners.landmark_default("nearest", 16):
            pass
