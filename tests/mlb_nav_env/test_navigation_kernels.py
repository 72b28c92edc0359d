"""The navigation stack's replanning decision: its kernels against brute force and
scipy's Dijkstra, and the switch that keeps the old rule."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
from scipy.sparse.csgraph import dijkstra

import mlb_nav_env
import planners
from mlb_nav_env._kernels import navigation as NK
from planners import CostModel

INFL = planners.ThesisInflation(radius=4, inscribed_radius=0.25)


def floor_map(rng: np.random.Generator, h: int = 30, w: int = 40) -> planners.Costmap:
    occ = np.zeros((h, w), bool)
    for _ in range(4):
        r, c = rng.integers(2, h - 6), rng.integers(2, w - 8)
        occ[r : r + 3, c : c + 6] = True
    return planners.Costmap.from_occupancy(occ, resolution=0.1, inflation=INFL)


def test_path_costs_sum_the_cost_models_weights_to_the_end(rng):
    cm = floor_map(rng)
    model = CostModel.thesis()
    path = planners.plan(cm, (1, 1), (28, 38), "dijkstra").path
    values = model.cell_values(planners.Costmap(np.arange(256, dtype=np.uint8)[None])).ravel()
    got = NK.path_costs(path, cm.costs, values, 0.5 * model.alpha, model.beta)
    want = [sum(model.weight(float(cm.costs[tuple(a)]), float(cm.costs[tuple(b)]),
                             bool(abs(a - b).sum() == 2))
                for a, b in zip(path[i:-1], path[i + 1 :], strict=True))
            for i in range(len(path))]
    np.testing.assert_allclose(got, want, rtol=1e-12)
    assert got[0] == pytest.approx(planners.plan(cm, (1, 1), (28, 38), "dijkstra").cost)


def test_blocked_ahead_and_nearest_match_numpy(rng):
    costs = rng.integers(0, 256, size=(20, 30)).astype(np.uint8)
    cells = np.stack([rng.integers(0, 20, 50), rng.integers(0, 30, 50)], axis=1)
    arc = np.concatenate([[0.0], np.cumsum(rng.uniform(0.05, 0.2, 49))])
    for _ in range(200):
        lo, hi = sorted(rng.uniform(-1.0, 8.0, 2))
        i0, i1 = np.searchsorted(arc, lo), np.searchsorted(arc, hi)
        seg = cells[max(i0, 1) : i1 + 1]
        want = bool(len(seg)) and bool((costs[seg[:, 0], seg[:, 1]] >= 253).any())
        assert NK.blocked_ahead(cells, arc, lo, hi, costs) == want
        i, r, c = int(rng.integers(0, 50)), int(rng.integers(0, 20)), int(rng.integers(0, 30))
        d = ((cells[i:] - [r, c]) ** 2).sum(axis=1)
        assert NK.nearest_from(cells, i, r, c) == i + int(np.argmin(d))
    assert not NK.blocked_ahead(np.zeros((0, 2), np.int64), np.zeros(0), 0.0, 5.0, costs)


def _lower_bounds(opened, w, robot, goal, table):
    """Brute force: octile and landmark bounds on both legs, per opened flat cell."""
    def octile(a, b):
        dr = np.abs(a // w - b // w)
        dc = np.abs(a % w - b % w)
        return np.maximum(dr, dc) + (math.sqrt(2.0) - 1.0) * np.minimum(dr, dc)

    def lm(a, b):
        if table.shape[1] == 0:
            return np.zeros(len(a))
        with np.errstate(invalid="ignore"):
            return np.nan_to_num(np.abs(table[a] - table[b]), nan=0.0).max(axis=1)

    with np.errstate(over="ignore"):  # unreachable cells: infinite bounds
        return (np.maximum(octile(opened, robot), lm(opened, robot))
                + np.maximum(octile(opened, goal), lm(opened, goal)))


@pytest.mark.parametrize("tables", [True, False])
def test_cheaper_through_is_the_brute_force_bound_and_never_misses_a_cheaper_path(rng, tables):
    checked = 0
    for _ in range(12):
        floor = floor_map(rng)
        h, w = floor.shape
        table = (planners.default_landmarks(floor).table if tables
                 else np.zeros((h * w, 0)))
        free = np.flatnonzero(floor.costs.ravel() < 253)
        # The map of the last plan and the map now: the floor with added obstacles.
        before = floor.costs.ravel().copy()
        now = floor.costs.ravel().copy()
        before[rng.choice(free, 120, replace=False)] = 254
        now[rng.choice(free, 60, replace=False)] = 254
        robot, goal = (int(v) for v in rng.choice(free, 2, replace=False))
        if now[robot] >= 253 or now[goal] >= 253:
            continue
        changed = np.flatnonzero(before != now)
        opened = changed[(now[changed] < 253) & (before[changed] >= 253)]
        cm = planners.Costmap(now.reshape(h, w), resolution=0.1)
        graph = planners.to_csgraph(cm)
        d = dijkstra(graph, indices=[robot, goal])
        through = d[0, opened] + d[1, opened]  # the cheapest path via each opened cell
        lb = _lower_bounds(opened, w, robot, goal, table)
        assert (lb <= through + 1e-9).all()  # bounds, as the decision needs
        for bound in (float(through.min()) if len(opened) else 10.0,
                      float(lb.min()) + 1e-6 if len(opened) else 10.0,
                      float(lb.min()) if len(opened) else 10.0):
            got = NK.cheaper_through(changed, len(changed), now, before, w, robot, goal,
                                     table, bound)
            assert got == bool((lb < bound).any())
            if not got:  # no path through an opened cell is cheaper than the bound
                assert not (through < bound - 1e-9).any()
            checked += 1
    assert checked >= 18


def test_replan_check_must_be_a_bool():
    with pytest.raises(ValueError, match="replan_check"):
        gym.make(mlb_nav_env.DYNAMIC_ENV_ID, replan_check="no")


def test_without_the_check_every_changed_period_replans_and_with_it_fewer():
    counts = {}
    for check in (False, True):
        env = gym.make(mlb_nav_env.DYNAMIC_ENV_ID, layout="open", map_knowledge="full",
                       replan_check=check)
        policy = mlb_nav_env.PurePursuit.for_env(env)
        replans = 0
        for seed in (3, 4):
            obs, _ = env.reset(seed=seed)
            for _ in range(300):
                obs, _, terminated, truncated, info = env.step(policy(obs))
                if terminated or truncated:
                    break
            replans += info["replans"]
        counts[check] = replans
    # Full knowledge: the agents change the map every step, so without the check about
    # one replan a second; with it only those that may pay.
    assert counts[False] > counts[True] > 0
