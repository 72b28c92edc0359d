"""Task spots, the seeded stream and the assigner against brute force."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import planners
from mlb_nav_env.fleet.tasks import assign, pick_costs, task_spots


def _greedy_reference(c):
    c = c.copy()
    out = [-1] * c.shape[0]
    while np.isfinite(c).any():
        r, k = np.unravel_index(np.argmin(np.where(np.isfinite(c), c, np.inf)), c.shape)
        out[r] = int(k)
        c[r, :] = np.inf
        c[:, k] = np.inf
    return out


def _best_total(c):
    rows, cols = c.shape
    best = (np.inf, -1)
    wide = rows <= cols
    perms = (itertools.permutations(range(cols), rows) if wide
             else itertools.permutations(range(rows), cols))
    for perm in perms:
        pairs = (list(zip(range(rows), perm, strict=True)) if wide
                 else list(zip(perm, range(cols), strict=True)))
        vals = [c[r, k] for r, k in pairs]
        finite = [v for v in vals if np.isfinite(v)]
        key = (-len(finite), sum(finite))
        if key < best:
            best = key
    return best


@settings(max_examples=80, deadline=None)
@given(st.integers(0, 100_000))
def test_assignment_against_brute_force(seed):
    rng = np.random.default_rng(seed)
    rows, cols = int(rng.integers(1, 5)), int(rng.integers(1, 6))
    c = rng.integers(1, 20, (rows, cols)).astype(float)
    c[rng.random((rows, cols)) < 0.2] = np.inf
    g = assign(c, "greedy")
    # Greedy (nearest first): same total as the reference's (ties may pick other pairs).
    ref = _greedy_reference(c)
    assert sum(c[r, k] for r, k in enumerate(g) if k >= 0) == sum(
        c[r, k] for r, k in enumerate(ref) if k >= 0)
    h = assign(c, "hungarian")
    assert len(set(int(k) for k in h if k >= 0)) == int((h >= 0).sum())  # a matching
    used = [c[r, k] for r, k in enumerate(h) if k >= 0]
    assert all(np.isfinite(used))
    n_best, total_best = _best_total(c)
    assert (-len(used), sum(used)) == (n_best, total_best)


def test_assign_bad_input():
    with pytest.raises(ValueError, match="method"):
        assign(np.zeros((2, 2)), "auction")
    with pytest.raises(ValueError, match="2-D"):
        assign(np.zeros(3))
    with pytest.raises(ValueError, match="NaN"):
        assign(np.array([[np.nan]]))


def test_spots_and_pick_costs_on_the_thesis_warehouse():
    import warehouses

    lay = warehouses.generate("thesis")
    cm = lay.to_costmap(resolution=0.1, inflation_cells=8, inscribed_radius=0.5)
    spots = task_spots(cm, lay)
    assert len(spots.picks) >= 20 and len(spots.drops) == 9 and len(spots.chargers) == 4
    for p in np.vstack([spots.picks, spots.drops]):
        r, c = cm.world_to_cell(p)
        assert cm.costs[r, c] < planners.INSCRIBED
    robots = spots.drops[:3]
    costs, plans = pick_costs(cm, robots, spots.picks[:6], candidates=None)
    for (r, t), res in plans.items():
        one = planners.plan(cm, robots[r], spots.picks[t], frame="world")
        assert res.cost == pytest.approx(one.cost)
        assert costs[r, t] == pytest.approx(one.cost)
    few, _ = pick_costs(cm, robots, spots.picks[:6], candidates=2)
    assert (np.isfinite(few).sum(axis=1) == 2).all()


def test_drop_slots_know_their_station():
    import warehouses

    lay = warehouses.generate("thesis")
    cm = lay.to_costmap(resolution=0.1, inflation_cells=8, inscribed_radius=0.5)
    one = task_spots(cm, lay)
    three = task_spots(cm, lay, drop_slots=3)
    assert np.array_equal(one.drop_groups, np.arange(len(one.drops)))
    places = [p for p in lay.places if p.kind is not warehouses.PlaceKind.CHARGER]
    assert len(np.unique(three.drop_groups)) == len(places)
    for g in np.unique(three.drop_groups):
        pts = three.drops[three.drop_groups == g]
        assert 1 <= len(pts) <= 3
        # the slots of one station lie 0.8 m apart beside its own spot, nearer to it
        # than to any other station's
        centre = np.array(places[int(g)].xy)
        far = min(np.hypot(*(np.array(p.xy) - centre)) for p in places if p is not places[int(g)])
        assert (np.hypot(*(pts - centre).T) <= 0.8 + 1.5).all()
        assert (np.hypot(*(pts - centre).T) < far / 2).all()
    k = int(np.flatnonzero(np.bincount(three.drop_groups) > 1)[0])
    first = int(np.flatnonzero(three.drop_groups == k)[1])
    slots = three.slots_of(first)
    assert slots[0] == first and set(slots) == set(np.flatnonzero(three.drop_groups == k))
    moved = three.map(lambda p: np.round(p))  # map keeps each kept drop's station
    assert len(moved.drop_groups) == len(moved.drops)
    with pytest.raises(ValueError, match="drop_groups"):
        type(three)(three.picks, three.drops, three.chargers, np.zeros(2, np.int64))
