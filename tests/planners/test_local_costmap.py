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
