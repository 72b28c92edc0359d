"""The local costmap: lidar marking and clearing, windowed inflation against a full
rebuild, and replanning on it against a fresh plan."""

from __future__ import annotations

import math

import numpy as np
import pytest

import planners
from planners import LocalCostmap

INFL = planners.ThesisInflation(radius=4, inscribed_radius=0.25)


def full_costs(occ: np.ndarray, res: float = 0.1) -> np.ndarray:
    return planners.Costmap.from_occupancy(occ, resolution=res, inflation=INFL).costs


def test_a_hit_marks_and_inflates_and_a_later_free_ray_clears() -> None:
    known = np.zeros((50, 80), bool)
    lc = LocalCostmap(known, 0.1, (0.0, 0.0), INFL)
    assert lc.observe((1.05, 2.55, 0.0), [3.0], [0.0], 6.0) == 1  # hit at x = 4.05 m
    assert lc.occupancy[25, 40]
    np.testing.assert_array_equal(lc.costmap.costs, full_costs(lc.occupancy))
    # The obstacle moved away: the same ray now reaches 5 m, passing through the cell.
    assert lc.observe((1.05, 2.55, 0.0), [5.0], [0.0], 6.0) == 2  # cleared + new hit
    assert not lc.occupancy[25, 40] and lc.occupancy[25, 60]
    np.testing.assert_array_equal(lc.costmap.costs, full_costs(lc.occupancy))
    assert lc.observe((1.05, 2.55, 0.0), [6.0], [0.0], 6.0) == 1  # no hit: only clears
    assert not lc.occupancy.any()
    np.testing.assert_array_equal(lc.costmap.costs, full_costs(lc.occupancy))


def test_known_obstacles_are_never_cleared() -> None:
    known = np.zeros((30, 30), bool)
    known[15, 20] = True
    lc = LocalCostmap(known, 0.1, (0.0, 0.0), INFL)
    assert lc.observe((0.55, 1.55, 0.0), [2.9], [0.0], 3.0) == 0  # the ray runs past it
    assert lc.occupancy[15, 20]


def test_random_scans_keep_costs_equal_to_a_full_rebuild_and_plans_exact() -> None:
    rng = np.random.default_rng(0)
    known = np.zeros((60, 90), bool)
    known[[0, -1], :] = known[:, [0, -1]] = True
    truth = known.copy()
    for _ in range(12):  # unknown pallets
        r, c = rng.integers(5, 55), rng.integers(5, 85)
        truth[r : r + 3, c : c + 3] = True
    lc = LocalCostmap(known, 0.1, (0.0, 0.0), INFL)
    angles = np.arange(24) * (2 * math.pi / 24)
    for _ in range(15):
        free = np.argwhere(~truth)
        r, c = free[rng.integers(len(free))]
        x, y = (c + 0.5) * 0.1, (r + 0.5) * 0.1
        ranges = []
        for a in angles:  # a plain ray march on the true map
            t = 0.0
            while t < 3.0:
                cr, cc = int((y + t * math.sin(a)) / 0.1), int((x + t * math.cos(a)) / 0.1)
                if truth[cr, cc]:
                    break
                t += 0.02
            ranges.append(min(t, 3.0))
        lc.observe((x, y, 0.0), ranges, angles, 3.0)
        assert (lc.occupancy & ~truth).sum() <= 40  # few spurious marks at most
        np.testing.assert_array_equal(lc.costmap.costs, full_costs(lc.occupancy))
    fresh = planners.Costmap.from_occupancy(lc.occupancy, resolution=0.1, inflation=INFL)
    free = np.argwhere(fresh.costs == 0)
    for _ in range(5):
        s, g = (free[i] for i in rng.choice(len(free), 2, replace=False))
        sxy, gxy = fresh.cell_to_world(s), fresh.cell_to_world(g)
        try:
            want = planners.dijkstra(fresh, tuple(s), tuple(g)).cost
        except planners.NoPathError:
            with pytest.raises(planners.NoPathError):
                lc.plan(sxy, gxy)
            continue
        got = lc.plan(sxy, gxy)
        assert got.cost == pytest.approx(want, rel=1e-9)
        assert not lc.blocked(got.path)


def test_bad_scans_are_refused() -> None:
    lc = LocalCostmap(np.zeros((10, 10), bool), 0.1, (0.0, 0.0), INFL)
    with pytest.raises(ValueError, match="differ"):
        lc.observe((0.5, 0.5, 0.0), [1.0, 2.0], [0.0], 3.0)
    with pytest.raises(ValueError, match="finite"):
        lc.observe((0.5, 0.5, 0.0), [float("nan")], [0.0], 3.0)


@pytest.mark.parametrize("band", ["full", "inscribed"])
def test_changes_spread_over_the_map_reinflate_tile_by_tile_like_a_full_rebuild(band) -> None:
    rng = np.random.default_rng(7)
    known = np.zeros((260, 300), bool)
    known[[0, -1], :] = known[:, [0, -1]] = True
    known[100:110, 20:280] = True
    base = planners.Costmap.from_occupancy(known, resolution=0.1, inflation=INFL)
    lc = LocalCostmap(known, 0.1, (0.0, 0.0), INFL, base=base, band=band, margin=0.1)
    added = INFL if band == "full" else planners.ThesisInflation(0, INFL.inscribed_radius + 0.1)
    for _ in range(6):  # blobs all over the map at once, as agents with full knowledge
        blobs = [np.argwhere(np.ones((4, 5), bool)) + rng.integers([0, 0], [255, 294])
                 for _ in range(int(rng.integers(2, 9)))]
        cells = np.concatenate(blobs)
        lc.track(cells)
        extra = np.zeros_like(known)
        extra[cells[:, 0], cells[:, 1]] = True
        if band == "full":
            want = full_costs(known | extra)
        else:
            want = np.maximum(base.costs, planners.Costmap.from_occupancy(
                extra & ~known, resolution=0.1, inflation=added).costs)
        np.testing.assert_array_equal(lc.costmap.costs, want)


def test_the_replanner_gets_the_net_changes_and_ends_as_a_fresh_one_on_the_map() -> None:
    """Scans and tracks between plans reach the replanner as one edit of the net changes
    (with the inscribed band and the base's tables, without the cheaper-move bookkeeping):
    its graph then equals one built afresh on the map, and its plans are exact."""
    rng = np.random.default_rng(16)
    occ = np.zeros((40, 60), bool)
    occ[10:13, 8:45] = True
    occ[25:28, 15:55] = True
    base = planners.Costmap.from_occupancy(occ, resolution=0.1, inflation=INFL)
    lm = planners.default_landmarks(base)
    lc = LocalCostmap(occ, 0.1, (0.0, 0.0), INFL, base=base, landmarks=lm,
                      band="inscribed", margin=0.1)
    lc.persistence = lc.steady_persistence = 0.3  # marks expire: the map stays open
    angles = np.linspace(-math.pi, math.pi, 24, endpoint=False)
    plans = 0
    for step in range(30):
        lc.track(rng.integers([6, 6], [34, 54], size=(int(rng.integers(0, 12)), 2)))
        ranges = rng.uniform(0.3, 1.2, 24)
        lc.observe((float(rng.uniform(0.5, 5.5)), 2.0, 0.0), ranges, angles, 4.0, t=0.1 * step)
        if step % 5 != 4:
            continue
        got = _cost_or_none(lc.plan)
        fresh = planners.Replanner(lc.costmap)
        want = _cost_or_none(lambda s, g, r=fresh: r.plan(s, g, frame="world"))
        assert got == pytest.approx(want, rel=1e-12) if want is not None else got is None
        plans += got is not None
        np.testing.assert_array_equal(lc.replanner._costs, lc.costs)
        g, f = lc.replanner._graph, fresh._graph
        np.testing.assert_array_equal(g.nbr, f.nbr)
        np.testing.assert_array_equal(g.cval, f.cval)
        assert not lc.replanner.tables_stale and lc.replanner.landmarks is lm
    assert plans >= 3


def _cost_or_none(plan) -> float | None:
    try:
        return plan((0.25, 0.15), (5.75, 3.85)).cost
    except planners.NoPathError:
        return None
