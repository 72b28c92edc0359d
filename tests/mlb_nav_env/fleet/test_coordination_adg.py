"""The action dependency graph against a slow reference on hand-made and planned plans,
and the planning kernel's steps (valid MAPF steps, never a rotation)."""

from __future__ import annotations

import numpy as np
import pytest

from mlb_nav_env.fleet.coordination._kernels import (
    cancel_rotations,
    plan_steps,
    rotation_blocks,
)
from mlb_nav_env.fleet.coordination.adg import DependencyGraph
from planners import mapf
from planners.mapf.problem import Graph

TOL = 0.2


def line_graph(n_cells: int) -> np.ndarray:
    """Centres [m] of cells 0 .. n-1 in a row, 1 m apart."""
    return np.stack([np.arange(n_cells, dtype=float), np.zeros(n_cells)], axis=1)


def visits_of(configs: np.ndarray) -> list[list[tuple[int, int]]]:
    """Each robot's visits ``(cell, entry time)`` of a (T, N) plan."""
    out = []
    for i in range(configs.shape[1]):
        v = [(int(configs[0, i]), 0)]
        for t in range(1, configs.shape[0]):
            if configs[t, i] != configs[t - 1, i]:
                v.append((int(configs[t, i]), t))
        out.append(v)
    return out


def reference_released(visits, done, ahead=1 << 30) -> list[int]:
    """Robot i may take visit k + 1 once every visit of that cell planned before it (by
    anyone, itself included) is done, visits 1 .. k are released, and fewer than
    ``ahead`` of them are after the one it has reached (``done[i]``)."""
    rel = []
    for i, vis in enumerate(visits):
        k = done[i]
        while k + 1 < len(vis) and k - done[i] < ahead:
            c, t = vis[k + 1]
            if not all(done[j] > m for j, vj in enumerate(visits)
                       for m, (c2, t2) in enumerate(vj) if c2 == c and t2 < t):
                break
            k += 1
        rel.append(k)
    return rel


def check_against_reference(centres, configs, rng, chunks=3, ahead=1 << 30):
    """Drive the graph with robots that jump to random released centres; compare every
    robot's released cells with the reference and check that no cell is held twice."""
    n = configs.shape[1]
    visits = visits_of(configs)
    adg = DependencyGraph(centres, configs[0].astype(np.int32), TOL, capacity=4,
                          ahead=ahead)
    cuts = np.sort(rng.choice(np.arange(1, configs.shape[0]), size=chunks - 1,
                              replace=False)) if configs.shape[0] > chunks else []
    parts = np.split(configs[1:], np.asarray(cuts, int) - 1)
    appended_t = 0
    pos = centres[configs[0]].copy()
    done = [0] * n
    for _ in range(2000):
        if parts and (appended_t == 0 or rng.random() < 0.1):
            part = parts.pop(0)
            adg.append(part)
            appended_t += len(part)
        adg.track(pos)
        known = [[v for v in vis if v[1] <= appended_t] for vis in visits]
        ref = reference_released(known, done, ahead)
        held = []
        for i in range(n):
            want = [c for c, _ in known[i][done[i]:ref[i] + 1]]
            assert adg.chain(i, released_only=True) == want, (i, done, ref)
            held += want
        assert len(held) == len(set(held)), "a cell is held by two robots"
        if not parts and all(done[i] == len(visits[i]) - 1 for i in range(n)):
            return True
        i = int(rng.integers(n))
        if ref[i] > done[i]:
            done[i] = int(rng.integers(done[i] + 1, ref[i] + 1))
            pos[i] = centres[visits[i][done[i]][0]]
    return False


def test_follower_waits_until_the_leader_reached_the_next_centre():
    c = line_graph(4)
    # robot 0: 1 -> 2 -> 3; robot 1 follows: 0 -> 1 -> 2, one step behind
    configs = np.array([[1, 0], [2, 1], [3, 2]])
    adg = DependencyGraph(c, configs[0].astype(np.int32), TOL)
    adg.append(configs[1:])
    pos = c[configs[0]].copy()
    adg.track(pos)
    assert adg.chain(0, True) == [1, 2, 3] and adg.chain(1, True) == [0]
    assert adg.waiting_for.tolist() == [-1, 0]
    pos[0] = (1.7, 0.1)  # more than TOL before cell 2's centre: cell 1 not left yet
    adg.track(pos)
    assert adg.chain(1, True) == [0]
    pos[0] = (1.85, -0.05)  # within TOL of cell 2's centre: cell 1 is free
    adg.track(pos)
    assert adg.chain(0, True) == [2, 3] and adg.chain(1, True) == [0, 1]
    pos[0] = (2.6, 0.1)  # on segment 2-3, off both centres: still holds 2
    adg.track(pos)
    assert adg.chain(1, True) == [0, 1]
    pos[0] = (3.0, 0.0)
    adg.track(pos)
    assert adg.chain(1, True) == [0, 1, 2]


def test_planned_order_holds_whatever_arrives_first():
    # a crossing: cell 4 is the centre of a plus; robot 0 goes 3 -> 4 -> 5 at t 1, 2,
    # robot 1 goes 1 -> 4 -> 7 at t 3, 4 (after robot 0)
    c = np.array([[x, y] for y in range(3) for x in range(3)], float)
    configs = np.array([[3, 1], [4, 1], [5, 1], [5, 1], [5, 4], [5, 7]])
    adg = DependencyGraph(c, configs[0].astype(np.int32), TOL)
    adg.append(configs[1:])
    pos = c[configs[0]].copy()
    adg.track(pos)
    assert adg.chain(1, True) == [1] and adg.waiting_for[1] == 0
    for _ in range(5):  # robot 0 delayed: robot 1 keeps waiting
        adg.track(pos)
        assert adg.chain(1, True) == [1]
    pos[0] = c[4]
    adg.track(pos)
    assert adg.chain(1, True) == [1]  # robot 0 is *in* the crossing
    pos[0] = c[5]
    adg.track(pos)
    assert adg.chain(1, True) == [1, 4, 7]


def test_off_track_robot_keeps_its_cells():
    c = line_graph(3)
    adg = DependencyGraph(c, np.array([0, 2], np.int32), TOL)
    adg.append(np.array([[1, 2]]))
    adg.track(np.array([[0.5, 0.5], [2.0, 0.0]]))
    assert adg.off_track.tolist() == [True, False]
    assert adg.chain(0, True) == [0, 1]


def pibt_plan(grid: np.ndarray, n: int, steps: int, seed: int,
              closed_share: float = 0.0) -> np.ndarray:
    """A lifelong plan by the coordinator's kernel, goals redrawn when reached; with
    ``closed_share``, that share of the cells not started on is closed (``closed``)."""
    g = Graph.from_grid(grid)
    rng = np.random.default_rng(seed)
    conf = rng.choice(g.n_vertices, n, replace=False).astype(np.int32)
    others = np.setdiff1d(np.arange(g.n_vertices), conf)
    closed = np.sort(rng.choice(others, int(closed_share * len(others)),
                                replace=False)).astype(np.int32)
    is_closed = np.zeros(g.n_vertices, bool)
    is_closed[closed] = True
    goal = rng.integers(g.n_vertices, size=n).astype(np.int32)
    from planners.mapf._kernels.bfs import bfs_tables

    dist = np.empty((n, g.n_vertices), np.int32)
    bfs_tables(g.nbr, g.deg, goal, dist)
    prio = rng.random(n)
    state = np.array([seed + 1], np.uint64)
    n_v = g.n_vertices
    scratch = (np.full(n_v, -1, np.int32), np.full(n_v, -1, np.int32),
               np.full(n, -1, np.int32), np.empty((n, 5), np.int32),
               np.empty((n, 5), np.float64), np.empty(n, np.int32), np.empty(n, np.int8),
               np.empty(n, np.int32), np.empty(n_v + n, np.int32))
    configs = [conf.copy()]
    for _ in range(steps):
        out = np.empty((1, n), np.int32)
        plan_steps(1, g.nbr, g.deg, dist, goal, conf, prio, state, True, out, *scratch, 4,
                   np.full(n, 1 << 30, np.int32), closed, is_closed, np.zeros(0, np.int32))
        configs.append(out[0].copy())
        at = conf == goal
        if at.any():
            goal[at] = rng.integers(g.n_vertices, size=int(at.sum()))
            bfs_tables(g.nbr, g.deg, goal, dist)
    if closed_share:
        return g, np.array(configs), closed
    return g, np.array(configs)


def has_rotation(prev: np.ndarray, nxt: np.ndarray) -> bool:
    occ = {int(c): i for i, c in enumerate(prev)}
    for s in range(len(prev)):
        a, seen = s, set()
        while a is not None and a not in seen:
            seen.add(a)
            a = occ.get(int(nxt[a])) if nxt[a] != prev[a] else None
        if a is not None and a == s:
            return True
    return False


@pytest.mark.parametrize("seed", range(8))
def test_planned_steps_are_valid_and_never_rotate(seed):
    grid = np.zeros((5, 6), bool)
    grid[2, 1:5] = True  # a ring around a wall: rotations tempt PIBT
    g, configs = pibt_plan(grid, 6 + seed % 5, 60, seed)
    paths = g.cells[configs.T]  # (N, T, 2)
    mapf.validate(grid, paths[:, 0], paths[:, -1], paths)
    for t in range(1, configs.shape[0]):
        assert not has_rotation(configs[t - 1], configs[t])


@pytest.mark.parametrize("seed", range(10))
def test_dependency_graph_matches_the_reference_and_finishes(seed):
    grid = np.zeros((4, 5), bool)
    grid[1, 1] = grid[2, 3] = True
    rng = np.random.default_rng(seed)
    g, configs = pibt_plan(grid, 3 + seed % 5, 25, seed)
    centres = g.cells[:, ::-1].astype(float)  # 1 m cells
    assert check_against_reference(centres, configs, rng)


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("ahead", [1, 2, 4])
def test_released_visits_ahead_are_capped(seed, ahead):
    # N = 20, seed 1002: a robot 10 m away held a 16-cell released path through the cell
    # in front of a robot at a drop slot. With the cap a robot holds at most ``ahead``
    # cells beyond its own; the graph still matches the reference and finishes.
    grid = np.zeros((4, 5), bool)
    grid[1, 1] = grid[2, 3] = True
    rng = np.random.default_rng(100 + seed)
    g, configs = pibt_plan(grid, 3 + seed % 4, 25, seed)
    centres = g.cells[:, ::-1].astype(float)
    assert check_against_reference(centres, configs, rng, ahead=ahead)


def test_a_long_free_path_is_released_a_few_cells_at_a_time():
    c = line_graph(8)
    configs = np.array([[k] for k in range(8)])
    adg = DependencyGraph(c, configs[0].astype(np.int32), TOL, ahead=3)
    adg.append(configs[1:])
    pos = c[[0]].copy()
    adg.track(pos)
    assert adg.chain(0, True) == [0, 1, 2, 3]
    pos[0] = c[2]
    adg.track(pos)
    assert adg.chain(0, True) == [2, 3, 4, 5]
    assert adg.waiting_for.tolist() == [-1]  # capped, not waiting for anyone


def test_rotation_kernels_on_a_square():
    # 2 x 2 cells 0 1 / 2 3; agents 0..3 rotate 0->1->3->2->0; agent 4 waits on cell 4
    q_from = np.array([0, 1, 3, 2, 4], np.int32)
    q_to = np.array([1, 3, 2, 0, 4], np.int32)
    occ_now = np.full(6, -1, np.int32)
    occ_now[q_from] = np.arange(5)
    prio = np.array([0.5, 0.1, 0.9, 0.7, 0.3])
    nxt, mark, heads = np.empty(5, np.int32), np.empty(5, np.int8), np.empty(5, np.int32)
    blocks = np.empty(8, np.int32)
    assert rotation_blocks(q_from, q_to, occ_now, prio, nxt, mark, heads, blocks) == 1
    assert blocks[0] == 3  # agent 1 (lowest priority of the cycle) moves into cell 3
    occ_next = np.full(6, -1, np.int32)
    occ_next[q_to] = np.arange(5)
    assert cancel_rotations(q_from, q_to, occ_now, occ_next, nxt, mark, heads) == 4
    assert np.array_equal(q_to, q_from)
    assert occ_next[:5].tolist() == [0, 1, 3, 2, 4]
    # a chain into a free cell is left alone, and its follower too
    q_from = np.array([0, 1], np.int32)
    q_to = np.array([1, 2], np.int32)
    occ_now = np.full(3, -1, np.int32)
    occ_now[q_from] = [0, 1]
    occ_next = np.full(3, -1, np.int32)
    occ_next[q_to] = [0, 1]
    assert cancel_rotations(q_from, q_to, occ_now, occ_next, nxt[:2], mark[:2],
                            heads[:2]) == 0
    assert q_to.tolist() == [1, 2]


@pytest.mark.parametrize("seed", range(4))
def test_no_robot_is_planned_into_a_closed_cell(seed):
    # where a person or a forklift drives next (keep_out): no step ends there, and the
    # steps stay valid MAPF steps without rotations
    grid = np.zeros((12, 12), bool)
    grid[3:9:2, 2:10] = True  # racks: one-lane aisles
    _, configs, closed = pibt_plan(grid, 12, 150, seed, closed_share=0.15)
    assert len(closed) > 5
    assert not np.isin(configs, closed).any()
    for k in range(1, len(configs)):
        a, b = configs[k - 1], configs[k]
        assert not has_rotation(a, b)
        assert len(set(b.tolist())) == len(b)


def test_dropping_the_unreleased_visits_keeps_what_is_released():
    # three robots in a row of 8 cells, planned right then held up: dropping the plan
    # that is not released yet leaves every robot its released cells, each queue only
    # its released visit, and a new plan appends behind them
    centres = line_graph(8)
    adg = DependencyGraph(centres, np.array([0, 2, 4], np.int32), TOL)
    plan = np.array([[1, 3, 5], [2, 4, 6], [3, 5, 7]], np.int32)
    adg.append(plan)
    adg.track(centres[[0, 2, 4]])
    released = [adg.chain(i, True) for i in range(3)]
    assert released == [[0, 1], [2, 3], [4, 5, 6, 7]]  # the front robot is free
    adg.drop_unreleased()
    assert [adg.chain(i) for i in range(3)] == released
    for i, cells in enumerate(released):
        for c in cells:  # one visit per queue: the released one
            assert adg.v_robot[adg.q_head[c]] == i and adg.q_head[c] == adg.q_tail[c]
    assert adg.slots_in_use == sum(len(c) for c in released)
    # planned anew from the released ends: robot 0 follows robot 1, which waits
    adg.append(np.array([[2, 4, 7]], np.int32))
    adg.track(centres[[0, 2, 4]])
    assert adg.chain(0, True) == [0, 1] and adg.waiting_for[0] == 1


def test_recall_takes_back_visits_into_closed_cells_from_robots_at_rest():
    centres = line_graph(8)
    adg = DependencyGraph(centres, np.array([0, 7], np.int32), TOL)
    adg.append(np.array([[1, 7], [2, 7], [3, 7], [4, 7]], np.int32))
    pos = centres[[0, 7]].copy()
    adg.track(pos)
    assert adg.chain(0, True) == [0, 1, 2, 3, 4]
    closed = np.zeros(8, bool)
    closed[3] = True
    adg.drop_unreleased()
    swap = np.ones(2, bool)
    moving = np.array([False, False])
    assert adg.recall(pos, moving, closed, swap) == 0  # not at rest: it keeps them
    assert adg.recall(pos, np.array([True, True]), closed, swap) == 1
    assert adg.chain(0, True) == [0]  # within the tolerance of its cell: keeps that one
    assert adg.q_head[3] < 0 and adg.q_head[1] < 0  # the cells are free for others
    # between two cells, with the next one closed: it drives back to the current one
    adg.append(np.array([[1, 7], [2, 7]], np.int32))
    pos[0] = (0.5, 0.0)
    adg.track(pos)
    closed[:] = False
    closed[1] = True
    adg.drop_unreleased()
    assert adg.recall(pos, np.array([True, False]), closed, swap) == 1
    assert adg.chain(0, True) == [1, 0] and not swap[0]
    adg.track(pos)
    assert adg.chain(0, True) == [1, 0]  # still on the segment: it holds both
    pos[0] = (0.05, 0.0)
    adg.track(pos)
    assert adg.chain(0, True) == [0] and adg.q_head[1] < 0


def test_recall_never_sends_a_robot_back_into_a_blocked_cell():
    # N = 10, 10 people, seed 1015: a robot between two cells, the first of them closed
    # and then under a forklift that stopped on it, was sent back into it (and the
    # forklift, with the robot within reach of its corners, could not turn away).
    centres = line_graph(6)
    adg = DependencyGraph(centres, np.array([0], np.int32), TOL)
    adg.append(np.array([[1], [2]], np.int32))
    pos = np.array([[0.5, 0.0]])  # between cells 0 and 1: in both
    adg.track(pos)
    closed = np.zeros(6, bool)
    closed[:2] = True
    blocked = np.zeros(6, bool)
    blocked[0] = True
    swap = np.ones(1, bool)
    adg.drop_unreleased()
    assert adg.recall(pos, np.ones(1, bool), closed, swap, blocked) == 1
    assert adg.chain(0, True) == [0, 1] and swap[0]  # keeps both, drives on
    # the next cell blocked: back to the current one, even after a swap was used up
    adg.append(np.array([[2]], np.int32))
    adg.track(pos)
    blocked[:] = False
    blocked[1] = True
    swap[0] = False
    adg.drop_unreleased()
    assert adg.recall(pos, np.ones(1, bool), closed, swap, blocked) == 1
    assert adg.chain(0, True) == [1, 0]


def test_the_way_out_of_closed_cells_goes_around_blocked_ones_and_out_of_them():
    # cells 0 - 1 - 2 - 3 - 4 - 5 in a row, 0 .. 3 closed, 1 under an agent's body
    # (blocked): from 2 the way out is 2 steps (to 4), from 1 three (a robot may stand
    # on a blocked cell: N = 10 with people, seed 1004, one had no way out at all), and
    # none from 0, whose only way is through 1
    from mlb_nav_env.fleet.coordination._kernels import escape_row

    nbr = np.array([[1, -1], [0, 2], [1, 3], [2, 4], [3, 5], [4, -1]], np.int32)
    deg = np.array([1, 2, 2, 2, 2, 1], np.int32)
    closed = np.array([1, 1, 1, 1, 0, 0], bool)
    blocked = np.array([0, 1, 0, 0, 0, 0], bool)
    dist, src = np.empty(6, np.int32), np.empty(6, np.int32)
    escape_row(nbr, deg, closed, blocked, dist, src, np.empty(6, np.int32))
    assert dist.tolist() == [-1, 3, 2, 1, 0, 0]
    assert src.tolist() == [-1, 4, 4, 4, 4, 5]
