"""planners.mapf: input checks, validate against hand-made conflicts, MAPFResult scores."""

from __future__ import annotations

import numpy as np
import pytest

from planners import mapf
from planners.mapf import ConflictError, MAPFInputError

OPEN = np.zeros((3, 4), bool)


def _check(paths, starts, goals, grid=OPEN):
    with pytest.raises(ConflictError) as e:
        mapf.validate(grid, starts, goals, paths)
    return e.value


def test_valid_paths_pass():
    mapf.validate(OPEN, [(0, 0), (2, 3)], [(0, 2), (2, 1)],
                  [[(0, 0), (0, 1), (0, 2)], [(2, 3), (2, 2), (2, 1)]])


def test_vertex_conflict():
    e = _check([[(0, 0), (0, 1), (0, 2)], [(1, 1), (0, 1), (0, 0)]], [(0, 0), (1, 1)],
               [(0, 2), (0, 0)])
    assert (e.kind, e.agents, e.time, e.cell) == ("vertex", (0, 1), 1, (0, 1))


def test_edge_swap_conflict():
    e = _check([[(0, 0), (0, 1)], [(0, 1), (0, 0)]], [(0, 0), (0, 1)], [(0, 1), (0, 0)])
    assert (e.kind, e.agents, e.time) == ("edge", (0, 1), 0)


def test_agent_leaving_its_goal():
    # agent 1 sits on its goal, then leaves it for good
    e = _check([[(0, 0), (0, 1), (0, 2)], [(2, 0), (2, 0), (2, 1)]], [(0, 0), (2, 0)],
               [(0, 2), (2, 0)])
    assert (e.kind, e.agents, e.cell) == ("goal", (1,), (2, 1))


def test_leaving_and_returning_is_valid_and_costs_the_last_arrival():
    paths = np.array([[(0, 0), (0, 1), (0, 0)]])
    mapf.validate(OPEN, [(0, 0)], [(0, 0)], paths)
    assert mapf.arrival_times(paths, np.array([(0, 0)])).tolist() == [2]


def test_non_adjacent_move():
    e = _check([[(0, 0), (1, 1)]], [(0, 0)], [(1, 1)])
    assert (e.kind, e.agents, e.time, e.cell) == ("jump", (0,), 0, (1, 1))


def test_blocked_cell():
    grid = OPEN.copy()
    grid[0, 1] = True
    e = _check([[(0, 0), (0, 1), (0, 2)]], [(0, 0)], [(0, 2)], grid)
    assert (e.kind, e.agents, e.time, e.cell) == ("blocked", (0,), 1, (0, 1))


def test_wrong_start_and_off_grid():
    assert _check([[(0, 1), (0, 2)]], [(0, 0)], [(0, 2)]).kind == "start"
    assert _check([[(0, 3), (0, 4)]], [(0, 3)], [(0, 3)]).kind == "blocked"


def test_first_conflict_in_time_order():
    # a swap between t=0 and 1 comes before a vertex conflict at t=2
    paths = [[(0, 0), (0, 1), (1, 1)], [(0, 1), (0, 0), (0, 0)], [(2, 1), (2, 1), (1, 1)]]
    e = _check(paths, [(0, 0), (0, 1), (2, 1)], [(1, 1), (0, 0), (1, 1)])
    assert e.kind == "edge"


@pytest.mark.parametrize(
    ("starts", "goals", "grid", "match"),
    [
        ([(0, 1)], [(2, 2)], "blocked", "blocked"),
        ([(0, 0)], [(0, 1)], "blocked", "blocked"),
        ([(0, 0), (0, 0)], [(2, 2), (2, 3)], None, "not distinct"),
        ([(0, 0), (1, 0)], [(2, 2), (2, 2)], None, "not distinct"),
        ([(0, 0)], [(2, 2), (2, 3)], None, "same shape"),
        ([(0, 0, 1)], [(2, 2)], None, r"shape \(N, 2\)"),
        ([(5, 0)], [(2, 2)], None, "outside"),
        ([(0, 0)], [(0, 3)], "wall", "cannot be reached"),
    ],
)
def test_bad_instances(starts, goals, grid, match):
    g = OPEN.copy()
    if grid == "blocked":
        g[0, 1] = True
    if grid == "wall":
        g[:, 2] = True
    with pytest.raises(MAPFInputError, match=match):
        mapf.solve(g, starts, goals)


def test_bad_options():
    with pytest.raises(MAPFInputError, match="unknown MAPF solver"):
        mapf.solve(OPEN, [(0, 0)], [(2, 2)], "astar")
    with pytest.raises(MAPFInputError, match="time_limit"):
        mapf.solve(OPEN, [(0, 0)], [(2, 2)], time_limit=0)
    with pytest.raises(MAPFInputError, match="seed"):
        mapf.solve(OPEN, [(0, 0)], [(2, 2)], seed=-1)
    with pytest.raises(MAPFInputError, match="bool"):
        mapf.solve(np.full((3, 3), 0.5), [(0, 0)], [(2, 2)])


def test_result_scores():
    r = mapf.solve(OPEN, [(0, 0), (2, 3), (1, 1)], [(0, 3), (2, 0), (1, 1)], "cbs")
    assert r.solved and r.solver == "cbs"
    arrive = mapf.arrival_times(r.paths, np.array([(0, 3), (2, 0), (1, 1)]))
    assert r.sum_of_costs == arrive.sum() and r.makespan == arrive.max()
    assert r.paths.shape == (3, r.makespan + 1, 2)
    assert r.lower_bound == 3 + 3 + 0
    assert (r.paths[:, -1] == [(0, 3), (2, 0), (1, 1)]).all()
    assert r.history and r.history[-1][1] == r.sum_of_costs


def test_unsolvable_is_a_result_not_an_exception():
    corridor = np.zeros((1, 3), bool)
    r = mapf.solve(corridor, [(0, 0), (0, 2)], [(0, 2), (0, 0)], "lacam", time_limit=5)
    assert not r.solved and r.sum_of_costs == -1 and r.paths.shape == (2, 0, 2)
    assert np.isnan(r.suboptimality_bound)


def test_custom_solver_registers():
    spec = mapf.get_solver("lacam")
    mine = mapf.SolverSpec("my_lacam", spec.run, True, False, False, True, "test copy")
    mapf.register_solver(mine)
    try:
        r = mapf.solve(OPEN, [(0, 0)], [(2, 2)], "my_lacam")
        assert r.solved and r.solver == "my_lacam" and r.sum_of_costs == 4
    finally:
        del mapf.SOLVERS["my_lacam"]
