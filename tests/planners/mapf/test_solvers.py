"""planners.mapf solvers against independent answers: a brute-force joint-space search
(tests/planners/mapf_reference.py), validate on every solution, Moving AI instances."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from mapf_reference import optimal_sum_of_costs

from planners import mapf
from warehouses import read_movingai_map, read_scenarios

SOLVERS = ("pibt", "lacam", "lacam_star", "prioritized", "cbs")


def _tiny_instance(seed: int):
    """A random 3 x 4 grid with a few walls and 2-3 agents with reachable goals."""
    rng = np.random.default_rng(seed)
    while True:
        grid = rng.random((3, 4)) < 0.2
        free = np.argwhere(~grid)
        n = int(rng.integers(2, 4))
        if len(free) < n + 2:
            continue
        starts = free[rng.choice(len(free), n, replace=False)]
        goals = free[rng.choice(len(free), n, replace=False)]
        try:
            mapf.make_problem(grid, starts, goals)
        except mapf.MAPFInputError:
            continue
        return grid, starts, goals


def _corridor_with_pocket(length=7, pocket=3):
    grid = np.ones((2, length), bool)
    grid[1, :] = False
    grid[0, pocket] = False
    return grid, [(1, 0), (1, length - 1)], [(1, length - 1), (1, 0)]


@pytest.mark.parametrize("seed", range(12))
def test_cbs_is_optimal_against_brute_force(seed):
    grid, starts, goals = _tiny_instance(seed)
    want = optimal_sum_of_costs(grid, starts, goals)
    if want is None:
        # unsolvable: the complete solvers must not claim a solution
        r = mapf.solve(grid, starts, goals, "lacam", time_limit=5)
        assert not r.solved
        return
    r = mapf.solve(grid, starts, goals, "cbs", time_limit=20)
    assert r.solved
    mapf.validate(grid, starts, goals, r.paths)
    assert r.sum_of_costs == want


def test_brute_force_reference_on_a_hand_solved_swap():
    # one agent reaches the pocket above the middle cell at t=3 (it cannot be there
    # sooner), the other waits once beside it and arrives at t=5; the first comes back
    # down at t=4 and arrives at t=6: 5 + 6 = 11 (either agent may take the pocket)
    grid, starts, goals = _corridor_with_pocket(5, 2)
    assert optimal_sum_of_costs(grid, starts, goals) == 11
    assert mapf.solve(grid, starts, goals, "cbs").sum_of_costs == 11


@pytest.mark.parametrize("seed", range(6))
def test_lacam_star_reaches_the_optimum_on_tiny_instances(seed):
    grid, starts, goals = _tiny_instance(100 + seed)
    want = optimal_sum_of_costs(grid, starts, goals)
    if want is None:
        pytest.skip("unsolvable draw")
    r = mapf.solve(grid, starts, goals, "lacam_star", time_limit=2, seed=seed)
    mapf.validate(grid, starts, goals, r.paths)
    assert r.sum_of_costs == want


def _scen(movingai_dir, name, n):
    grid = read_movingai_map(movingai_dir / f"{name}.map")
    sc = read_scenarios(movingai_dir / f"{name}-random-1.scen")[:n]
    return (grid, np.array([s.start for s in sc]), np.array([s.goal for s in sc]))


@pytest.fixture(scope="module")
def movingai(shared_data):
    return shared_data / "movingai"


@pytest.mark.parametrize("name", ["random-32-32-20", "maze-32-32-2", "room-32-32-4"])
def test_cbs_on_32x32_maps_is_a_lower_bound_of_the_others(movingai, name):
    grid, starts, goals = _scen(movingai, name, 6)
    best = mapf.solve(grid, starts, goals, "cbs", time_limit=30)
    assert best.solved
    mapf.validate(grid, starts, goals, best.paths)
    assert best.sum_of_costs >= best.lower_bound
    for solver in ("lacam", "lacam_star", "prioritized"):
        r = mapf.solve(grid, starts, goals, solver, time_limit=2)
        assert r.solved, solver
        mapf.validate(grid, starts, goals, r.paths)
        assert r.sum_of_costs >= best.sum_of_costs, solver
    star = mapf.solve(grid, starts, goals, "lacam_star", time_limit=3)
    assert star.sum_of_costs == best.sum_of_costs


@pytest.mark.parametrize("solver", SOLVERS)
@pytest.mark.parametrize(("name", "n"), [("random-32-32-20", 30), ("room-32-32-4", 20),
                                         ("warehouse-10-20-10-2-1", 100)])
def test_every_solution_is_valid(movingai, solver, name, n):
    if solver == "cbs":
        n = min(n, 8)
    grid, starts, goals = _scen(movingai, name, n)
    r = mapf.solve(grid, starts, goals, solver, time_limit=3, seed=1)
    if solver in ("lacam", "lacam_star"):
        assert r.solved
    if r.solved:
        mapf.validate(grid, starts, goals, r.paths)
        assert r.sum_of_costs >= r.lower_bound
        assert r.paths.shape[:2] == (n, r.makespan + 1)


@pytest.mark.parametrize(("length", "pocket"), [(5, 2), (7, 1), (7, 3), (9, 1)])
def test_lacam_solves_a_corridor_swap_pibt_cannot(length, pocket):
    grid, starts, goals = _corridor_with_pocket(length, pocket)
    for seed in range(5):
        assert not mapf.solve(grid, starts, goals, "pibt", seed=seed, time_limit=2).solved
    r = mapf.solve(grid, starts, goals, "lacam", seed=0)
    assert r.solved
    mapf.validate(grid, starts, goals, r.paths)


@pytest.mark.parametrize("solver", ["pibt", "lacam", "prioritized", "cbs"])
def test_same_seed_same_paths(movingai, solver):
    grid, starts, goals = _scen(movingai, "random-32-32-20", 6 if solver == "cbs" else 40)
    a = mapf.solve(grid, starts, goals, solver, seed=7, time_limit=5)
    b = mapf.solve(grid, starts, goals, solver, seed=7, time_limit=5)
    assert a.solved and b.solved
    assert np.array_equal(a.paths, b.paths)


def test_seeds_change_tie_breaking(movingai):
    grid, starts, goals = _scen(movingai, "random-32-32-20", 40)
    paths = {mapf.solve(grid, starts, goals, "lacam", seed=s).paths.tobytes() for s in range(4)}
    assert len(paths) > 1


def test_lacam_star_history_improves(movingai):
    grid, starts, goals = _scen(movingai, "warehouse-10-20-10-2-1", 150)
    r = mapf.solve(grid, starts, goals, "lacam_star", time_limit=3)
    mapf.validate(grid, starts, goals, r.paths)
    costs = [c for _, c in r.history]
    times = [t for t, _ in r.history]
    assert costs == sorted(costs, reverse=True) and times == sorted(times)
    assert costs[-1] == r.sum_of_costs
    first = mapf.solve(grid, starts, goals, "lacam", time_limit=3)
    assert r.sum_of_costs <= first.sum_of_costs


@st.composite
def _instances(draw):
    h = draw(st.integers(2, 4))
    w = draw(st.integers(2, 4))
    cells = [(r, c) for r in range(h) for c in range(w)]
    blocked = draw(st.sets(st.sampled_from(cells), max_size=len(cells) // 4))
    free = [c for c in cells if c not in blocked]
    n = draw(st.integers(1, min(3, len(free))))
    starts = draw(st.permutations(free))[:n]
    goals = draw(st.permutations(free))[:n]
    grid = np.zeros((h, w), bool)
    for r, c in blocked:
        grid[r, c] = True
    return grid, starts, goals


# Derandomized: the same 40 instances in every run. Drawn afresh, they found the 3 x 4
# instance of test_cbs_is_slow_on_a_crowded_3x4_grid, which CBS needs minutes for.
@settings(max_examples=40, deadline=None, derandomize=True, database=None)
@given(_instances(), st.integers(0, 3))
def test_property_solutions_are_valid_and_cbs_optimal(inst, seed):
    grid, starts, goals = inst
    try:
        mapf.make_problem(grid, starts, goals)
    except mapf.MAPFInputError:
        return  # an unreachable goal: covered by the input tests
    want = optimal_sum_of_costs(grid, starts, goals)
    lacam = mapf.solve(grid, starts, goals, "lacam", seed=seed, time_limit=5)
    assert lacam.solved == (want is not None)
    if want is None:
        return
    for solver in ("lacam", "pibt", "pibt_swap", "prioritized", "cbs"):
        r = lacam if solver == "lacam" else mapf.solve(grid, starts, goals, solver,
                                                       seed=seed, time_limit=5)
        if r.solved:
            mapf.validate(grid, starts, goals, r.paths)
            assert r.sum_of_costs >= want
    assert mapf.solve(grid, starts, goals, "cbs", time_limit=20).sum_of_costs == want


def test_landmark_heuristic_is_a_lower_bound_and_keeps_cbs_optimal(movingai):
    from planners.mapf.problem import make_problem

    grid, starts, goals = _scen(movingai, "room-32-32-4", 6)
    exact = make_problem(grid, starts, goals)
    alt = make_problem(grid, starts, goals, heuristic="landmarks")
    reach = exact.dist >= 0
    assert ((alt.dist >= 0) == reach).all()
    assert (alt.dist[reach] <= exact.dist[reach]).all()
    assert ((alt.dist == 0) == (exact.dist == 0)).all()  # 0 only on the goal
    a = mapf.solve(grid, starts, goals, "cbs", time_limit=30)
    b = mapf.solve(grid, starts, goals, "cbs", time_limit=30, heuristic="landmarks")
    assert b.solved and b.sum_of_costs == a.sum_of_costs
    assert b.lower_bound <= a.lower_bound
    r = mapf.solve(grid, starts, goals, "lacam", heuristic="landmarks", time_limit=5)
    assert r.solved
    mapf.validate(grid, starts, goals, r.paths)
    with pytest.raises(mapf.MAPFInputError, match="unknown heuristic"):
        mapf.solve(grid, starts, goals, heuristic="euclid")


@pytest.mark.xfail(strict=True, reason="known: CBS needs 834,550 expansions (185 s) here")
def test_cbs_is_slow_on_a_crowded_3x4_grid():
    """A known weakness, kept as a reproduction (found by the property test above): three
    agents on a 3 x 4 grid with 3 blocked cells, optimal sum of costs 24 against a lower
    bound of 10. The brute-force joint search answers at once; CBS (no bypass, no
    conflict priorities) expands 834,550 nodes in 185 s before it proves 24."""
    grid = np.array([[0, 0, 0, 0], [0, 1, 0, 1], [1, 0, 0, 0]], bool)
    starts, goals = [(2, 3), (0, 1), (1, 0)], [(0, 2), (1, 2), (2, 2)]
    assert optimal_sum_of_costs(grid, starts, goals) == 24
    assert mapf.solve(grid, starts, goals, "cbs", time_limit=5).sum_of_costs == 24
