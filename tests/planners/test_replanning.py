"""Replanner: every replan after random edits equals scipy's optimum on the edited map;
tables are kept exactly while they bound the costs of the map now (judged against the map
they were built on), and rebuilt otherwise; rise-proof tables survive every cost rise."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from reference import Reference

import planners
from planners import Costmap, CostModel, NoPathError, Replanner, ThesisInflation

SEEDS = st.integers(0, 2**31 - 1)
PRESETS = st.sampled_from(["thesis", "uniform"])


def grid_sizes(lo: int, hi: int) -> st.SearchStrategy[tuple[int, int]]:
    """(rows, cols), each in lo..hi."""
    return st.tuples(st.integers(lo, hi), st.integers(lo, hi))


def free_pair(rng: np.random.Generator, costs: np.ndarray):
    """Two distinct passable cells (row, col), or None when there are not two."""
    free = np.argwhere(costs < 253)
    if len(free) < 2:
        return None
    return tuple(tuple(int(v) for v in free[i]) for i in rng.choice(len(free), 2, replace=False))


@settings(max_examples=30, deadline=None)
@given(
    seed=SEEDS,
    size=grid_sizes(6, 28),
    preset=PRESETS,
    corner=st.booleans(),
    raise_only=st.booleans(),
)
def test_replans_match_scipy_after_random_edits(seed, size, preset, corner, raise_only) -> None:
    rng = np.random.default_rng(seed)
    occ = rng.random(size) < 0.15
    cm = Costmap.from_occupancy(occ, inflation=ThesisInflation(radius=int(rng.integers(0, 4))))
    model = CostModel.preset(preset, corner_cutting=corner)
    rp = Replanner(cm, cost_model=model)
    costs = np.array(cm.costs)
    for _ in range(6):
        ref = Reference(Costmap(costs), model)
        pair = free_pair(rng, costs)
        if pair is None:
            return
        s, t = pair
        want = ref.costs_from([s])[0][t]
        for name in planners.PLANNERS:
            if np.isinf(want):
                with pytest.raises(NoPathError):
                    rp.plan(s, t, name)
                continue
            r = rp.plan(s, t, name)
            assert r.cost == pytest.approx(want, rel=1e-9), (name, rp.tables_stale)
            ref.assert_valid_path(r.path, s, t)
        k = int(rng.integers(1, 8))
        cells = np.argwhere(np.ones_like(costs, bool))[rng.choice(costs.size, k)]
        old = costs[cells[:, 0], cells[:, 1]].astype(int)
        new = rng.integers(0, 256, k)
        if raise_only:
            new = np.maximum(new, old)
        costs[cells[:, 0], cells[:, 1]] = new
        rp.update_cells(cells, new.astype(np.uint8))
        assert np.array_equal(rp.costmap.costs, costs)


def test_obstacles_keep_the_tables_and_openings_rebuild_them() -> None:
    occ = np.zeros((60, 90), bool)
    occ[[0, -1], :] = occ[:, [0, -1]] = True
    occ[1:50, 60] = True  # a wall in the tables' map
    cm = Costmap.from_occupancy(occ, inflation=None)
    rp = Replanner(cm, cost_model="uniform")
    first = rp.plan((30, 5), (30, 84))
    # a new wall open at the top, where the old one is open at the bottom: a real detour
    # (a wall with the old one's gap would leave a path of the same cost)
    wall = [(r, 45) for r in range(10, 59)]
    rp.update_cells(wall, 254)  # only removes moves: the tables stay lower bounds
    assert not rp.tables_stale
    kept = rp.plan((30, 5), (30, 84))
    assert kept.preprocessing_seconds == 0.0 and rp.rebuilds == 0
    assert kept.cost > first.cost + 10
    fresh = planners.dijkstra(rp.costmap, (30, 5), (30, 84), cost_model="uniform")
    assert kept.cost == pytest.approx(fresh.cost, rel=1e-12)
    rp.update_cells(wall[20:25], 0)  # a door in the new wall: back to the tables' map
    assert not rp.tables_stale
    rp.update_cells([(r, 60) for r in range(20, 25)], 0)  # a door in the old wall: cheaper
    assert rp.tables_stale
    rebuilt = rp.plan((30, 5), (30, 84))
    assert rp.rebuilds == 1 and rebuilt.preprocessing_seconds > 0 and not rp.tables_stale
    fresh = planners.dijkstra(rp.costmap, (30, 5), (30, 84), cost_model="uniform")
    assert rebuilt.cost == pytest.approx(fresh.cost, rel=1e-12)


def banded_map(seed: int, size: tuple[int, int], radius: int = 3) -> Costmap:
    """Random obstacles with the thesis inflation's graded bands around them."""
    rng = np.random.default_rng(seed)
    occ = rng.random(size) < 0.06
    return Costmap.from_occupancy(occ, inflation=ThesisInflation(radius=radius))


def near_bands(costs: np.ndarray) -> np.ndarray:
    """(N, 2) cells with a graded cost (1..252) in their 3 x 3 block."""
    graded = (costs > 0) & (costs < 253)
    pad = np.pad(graded, 1)
    h, w = costs.shape
    block = np.zeros_like(graded)
    for dr in range(3):
        for dc in range(3):
            block |= pad[dr : dr + h, dc : dc + w]
    return np.argwhere(block)


def assert_optimal(rp: Replanner, costs: np.ndarray, model: CostModel, s, t) -> None:
    """MLB A* on the replanner costs what scipy's Dijkstra finds on ``costs``."""
    want = Reference(Costmap(costs), model).costs_from([s])[0][t]
    r = rp.plan(s, t)
    assert r.cost == pytest.approx(want, rel=1e-9)


def landmark_bound(table: np.ndarray, t: int) -> np.ndarray:
    """The kernels' landmark bound toward flat cell t, in numpy: max_k |d(L_k, v) - d(L_k, t)|,
    landmarks unreachable from both skipped."""
    with np.errstate(invalid="ignore"):
        diff = np.abs(table - table[t])
    return np.nan_to_num(diff, nan=0.0, posinf=np.inf).max(axis=1, initial=0.0)


@settings(max_examples=25, deadline=None)
@given(
    seed=SEEDS,
    size=grid_sizes(8, 48),
    preset=PRESETS,
    corner=st.booleans(),
)
def test_rise_proof_tables_survive_every_rise(seed, size, preset, corner) -> None:
    rng = np.random.default_rng(seed)
    cm = banded_map(seed, size, radius=int(rng.integers(1, 5)))
    model = CostModel.preset(preset, corner_cutting=corner)
    rp = Replanner(cm, cost_model=model, tables="rise_proof")
    costs = np.array(cm.costs)
    pair = free_pair(rng, costs)
    if pair is None:
        return
    s, t = pair
    for step in range(6):
        ref = Reference(Costmap(costs), model)
        want = ref.costs_from([t])[0]  # cost to go to t (the weights are symmetric)
        if np.isinf(want[s]):
            break
        r = rp.plan(s, t)
        assert r.cost == pytest.approx(want[s], rel=1e-9), step
        assert rp.rebuilds == 0 and not rp.tables_stale
        bound = landmark_bound(rp.landmarks.table, t[0] * costs.shape[1] + t[1])
        ok = np.isfinite(want.ravel())
        assert np.all(bound[ok] <= want.ravel()[ok] * (1 + 1e-9) + 1e-9)
        # rises, half of them next to the bands, a third of them lethal
        pool = near_bands(costs)
        if len(pool) == 0 or rng.random() < 0.5:
            pool = np.argwhere(costs >= 0)
        cells = pool[rng.choice(len(pool), int(rng.integers(1, 12)))]
        old = costs[cells[:, 0], cells[:, 1]].astype(int)
        new = np.where(rng.random(len(cells)) < 0.3, 254, rng.integers(old, 256))
        if rng.random() < 0.4:  # or a person with its band steps in
            cells, new = person_at(costs, tuple(pool[rng.integers(len(pool))]))
        keep = ~((cells == s).all(1) | (cells == t).all(1))
        cells, new = cells[keep], new[keep]
        costs[cells[:, 0], cells[:, 1]] = new
        rp.update_cells(cells, new.astype(np.uint8))
        assert not rp.tables_stale


def stale_oracle(before: Reference, now: Reference, tables: str) -> bool:
    """Whether tables built on ``before`` need a rebuild on ``now``, from the written rules."""
    cells = now.passable_cells()
    if tables == "rise_proof":
        return any(
            not before.ok[r][c] or now.val[r][c] < before.val[r][c] for r, c in cells
        )
    for u in cells:
        for dr, dc in ((-1, 0), (1, 0), (0, -1), (0, 1), (-1, -1), (-1, 1), (1, -1), (1, 1)):
            v = (u[0] + dr, u[1] + dc)
            if now.move_allowed(u, v) and (
                not before.move_allowed(u, v)
                or now.weight(u, v) < before.weight(u, v) * (1 - 1e-12)
            ):
                return True
    return False


@settings(max_examples=30, deadline=None)
@given(
    seed=SEEDS,
    size=grid_sizes(6, 20),
    preset=PRESETS,
    corner=st.booleans(),
    unknown=st.booleans(),
    tables=st.sampled_from(["exact", "rise_proof"]),
)
@example(seed=29348, size=(6, 7), preset="thesis", corner=False, unknown=False,
         tables="exact")  # a start and goal in different regions (found by CI)
def test_staleness_is_judged_against_the_tables_map(
    seed, size, preset, corner, unknown, tables
) -> None:
    rng = np.random.default_rng(seed)
    cm = banded_map(seed, size, radius=2)
    model = CostModel.preset(preset, corner_cutting=corner, allow_unknown=unknown)
    rp = Replanner(cm, cost_model=model, tables=tables)
    costs = np.array(cm.costs)
    pair = free_pair(rng, costs)
    if pair is None:
        return
    s, t = pair
    built = Reference(Costmap(costs), model)
    if np.isinf(built.costs_from([s])[0][t]):
        with pytest.raises(NoPathError):  # two cells of different regions
            rp.plan(s, t)
        return
    rp.plan(s, t)
    rebuilds = 0
    for _ in range(10):
        # random edits, or an undo of everything since the tables were built
        if rng.random() < 0.25:
            new_costs = np.array([[v for v in row] for row in built.raw], np.uint8)
            cells = np.argwhere(new_costs != costs)
            new = new_costs[cells[:, 0], cells[:, 1]]
        else:
            cells = np.argwhere(costs >= 0)[rng.choice(costs.size, int(rng.integers(1, 6)))]
            new = rng.choice([0, 1, 50, 128, 252, 253, 254, 255], len(cells)).astype(np.uint8)
        cells_ok = ~((cells == s).all(1) | (cells == t).all(1))
        cells, new = cells[cells_ok], new[cells_ok]
        costs[cells[:, 0], cells[:, 1]] = new
        rp.update_cells(cells, new)
        now = Reference(Costmap(costs), model)
        stale = stale_oracle(built, now, tables)
        assert rp.tables_stale == stale
        if rng.random() < 0.3:
            want = now.costs_from([s])[0][t]
            if np.isinf(want):
                with pytest.raises(NoPathError):
                    rp.plan(s, t)
            else:
                assert rp.plan(s, t).cost == pytest.approx(want, rel=1e-9)
            rebuilds += int(stale)
            assert rp.rebuilds == rebuilds and not rp.tables_stale
            if stale:  # rebuilt on the map now
                built = now


def person_at(costs: np.ndarray, centre: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    """Cells and new costs of a lethal 3 x 3 person with its thesis band (radius 3) put on
    ``costs`` at ``centre``: the maximum of both maps, so every cell's cost rises or stays."""
    occ = np.zeros(costs.shape, bool)
    occ[max(centre[0] - 1, 0) : centre[0] + 2, max(centre[1] - 1, 0) : centre[1] + 2] = True
    stamp = Costmap.from_occupancy(occ, inflation=ThesisInflation(radius=3)).costs
    cells = np.argwhere(stamp > costs)
    return cells, stamp[cells[:, 0], cells[:, 1]]


def test_an_obstacle_that_comes_and_goes_keeps_exact_tables() -> None:
    cm = banded_map(3, (40, 50))
    costs = np.array(cm.costs)
    model = CostModel.thesis()
    rp = Replanner(cm)
    s, t = (0, 0), (39, 49)
    costs[s] = costs[t] = 0
    rp.update_cells([s, t], 0)
    rp.plan(s, t)  # builds the tables on this map
    # next to a band: rising cells meet the band's costs, and those moves get cheaper
    centre = tuple(np.argwhere((costs == 0) & (np.roll(costs, 1, axis=1) > 100))[0])
    cells, new = person_at(costs, centre)
    rp.update_cells(cells, new)
    assert rp.tables_stale
    rp.update_cells(cells, costs[cells[:, 0], cells[:, 1]])  # the person leaves again
    assert not rp.tables_stale
    assert_optimal(rp, costs, model, s, t)
    assert rp.rebuilds == 0
    graded = np.argwhere((costs > 0) & (costs < 253))[:3]
    costs[graded[:, 0], graded[:, 1]] = 0  # cheaper than the tables' map
    rp.update_cells(graded, 0)
    assert rp.tables_stale
    assert_optimal(rp, costs, model, s, t)
    assert rp.rebuilds == 1 and not rp.tables_stale


def test_a_drop_below_the_floor_rebuilds_rise_proof_tables_on_a_new_floor() -> None:
    cm = banded_map(5, (40, 50))
    costs = np.array(cm.costs)
    model = CostModel.thesis()
    s, t = (0, 0), (39, 49)
    costs[s] = costs[t] = 0
    cm = Costmap(costs.copy())
    rp = Replanner(cm, tables="rise_proof")
    assert_optimal(rp, costs, model, s, t)
    cell = tuple(np.argwhere((costs > 10) & (costs < 253))[0])
    floor = int(costs[cell])
    costs[cell] = floor - 10
    rp.update_cells([cell], floor - 10)  # below the floor
    assert rp.tables_stale
    assert_optimal(rp, costs, model, s, t)
    assert rp.rebuilds == 1 and not rp.tables_stale
    costs[cell] = floor
    rp.update_cells([cell], floor)  # a rise from the new floor
    assert not rp.tables_stale
    assert_optimal(rp, costs, model, s, t)
    assert rp.rebuilds == 1


def test_rise_proof_tables_compare_cost_values_not_uint8() -> None:
    costs = np.full((6, 6), 100, np.uint8)
    model = CostModel.thesis(allow_unknown=True, unknown_cost=0)
    rp = Replanner(Costmap(costs), cost_model=model, tables="rise_proof")
    rp.plan((0, 0), (5, 5))
    rp.update_cells([(2, 2)], 254)  # a rise
    assert not rp.tables_stale
    rp.update_cells([(2, 3)], 255)  # unknown: cost value 0, below the floor's 100
    assert rp.tables_stale


def test_given_landmarks_must_fit_the_kind_of_tables() -> None:
    cm = banded_map(1, (20, 20))
    model = CostModel.thesis()
    exact = planners.Landmarks.build(cm, model, count=4)
    low = planners.Landmarks.build(cm, model.lower_bound(), count=4)
    Replanner(cm, landmarks=exact)
    Replanner(cm, landmarks=low, tables="rise_proof")
    with pytest.raises(planners.LandmarkError, match="lower_bound"):
        Replanner(cm, landmarks=exact, tables="rise_proof")
    with pytest.raises(planners.LandmarkError, match="tables='exact'"):
        Replanner(cm, landmarks=low)
    other = Costmap(np.zeros((20, 20), np.uint8))
    with pytest.raises(planners.LandmarkError, match="other costs"):
        Replanner(other, landmarks=exact)
    with pytest.raises(ValueError, match="unknown tables 'lazy'"):
        Replanner(cm, tables="lazy")


def test_a_rising_cost_can_make_a_move_cheaper_under_the_thesis_model() -> None:
    costs = np.zeros((5, 5), np.uint8)
    costs[2, 3] = 100  # move (2,2)->(2,3) pays beta * 100
    rp = Replanner(Costmap(costs))
    rp.plan((2, 0), (2, 4))
    rp.update_cells([(2, 2)], 100)  # (2,2) rises to meet (2,3): that move gets cheaper
    assert rp.tables_stale


def test_bad_input() -> None:
    rp = Replanner(Costmap.from_occupancy(np.zeros((8, 8), bool)))
    with pytest.raises(ValueError, match="unknown planner"):
        rp.plan((0, 0), (7, 7), "rrt")
    with pytest.raises(planners.InvalidCellError, match="outside"):
        rp.update_cells([(8, 0)], 0)
    with pytest.raises(planners.CostmapError, match="shape"):
        rp.update(Costmap.from_occupancy(np.zeros((4, 4), bool)))
    rp.update_cells([(3, 3)], 254)
    with pytest.raises(planners.InvalidCellError, match="impassable"):
        rp.plan((3, 3), (7, 7))
