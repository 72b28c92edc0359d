"""A slow, obviously-correct optimal MAPF reference: Dijkstra over the joint state space.

Written from the rules of issue 14 alone (nothing from ``planners.mapf``): a state is every
agent's cell plus which agents have *committed* to rest on their goals for good. A step
moves every uncommitted agent to a 4-neighbour or keeps it in place (committed agents
stay), with no two agents on one cell and no two swapping; it costs the number of
uncommitted agents. An uncommitted agent on its goal may commit at no cost. The goal state
has every agent committed, so the cost of a cheapest way there is the optimal sum of
costs (each agent pays 1 per step until its last arrival). For tiny grids only.
"""

from __future__ import annotations

import heapq
import itertools

import numpy as np


def _moves(grid: np.ndarray, cell: tuple[int, int]) -> list[tuple[int, int]]:
    r, c = cell
    out = [cell]
    for dr, dc in ((-1, 0), (1, 0), (0, -1), (0, 1)):
        rr, cc = r + dr, c + dc
        if 0 <= rr < grid.shape[0] and 0 <= cc < grid.shape[1] and not grid[rr, cc]:
            out.append((rr, cc))
    return out


def optimal_sum_of_costs(grid, starts, goals, max_states: int = 2_000_000) -> int | None:
    """The optimal sum of costs, or None when no solution exists."""
    grid = np.asarray(grid, bool)
    starts = [tuple(int(x) for x in s) for s in starts]
    goals = [tuple(int(x) for x in g) for g in goals]
    n = len(starts)
    start = (tuple(starts), (False,) * n)
    best = {start: 0}
    heap = [(0, start)]
    while heap:
        cost, state = heapq.heappop(heap)
        if cost > best[state]:
            continue
        cells, done = state
        if all(done):
            return cost
        if len(best) > max_states:
            raise RuntimeError("reference search too large for this instance")
        # commit one agent resting on its goal (free)
        for i in range(n):
            if not done[i] and cells[i] == goals[i]:
                nd = (*done[:i], True, *done[i + 1:])
                nxt = (cells, nd)
                if cost < best.get(nxt, 1 << 60):
                    best[nxt] = cost
                    heapq.heappush(heap, (cost, nxt))
        # one joint step
        options = [[cells[i]] if done[i] else _moves(grid, cells[i]) for i in range(n)]
        step_cost = sum(not d for d in done)
        for nc in itertools.product(*options):
            if len(set(nc)) < n:
                continue
            if any(nc[i] == cells[j] and nc[j] == cells[i] and i != j
                   for i in range(n) for j in range(i + 1, n)):
                continue
            nxt = (tuple(nc), done)
            c2 = cost + step_cost
            if c2 < best.get(nxt, 1 << 60):
                best[nxt] = c2
                heapq.heappush(heap, (c2, nxt))
    return None
