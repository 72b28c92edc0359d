"""A slow, obviously-correct reference for the planners, written from the cost model's rules.

Nothing here imports the package's graph, kernels or ``to_csgraph``: the graph is built cell
by cell in plain Python from ``costmap.costs`` (uint8) and the written rules, and the oracle
costs come from ``scipy.sparse.csgraph.dijkstra``.

Rules (issue 2, sections 2, 3 and 6):

- a cell is passable iff its cost < 253, or its cost == 255 and ``allow_unknown``;
- 8-connected moves; a diagonal move needs both orthogonal neighbours it passes to be
  passable unless ``corner_cutting``;
- ``w(u, v) = step * (1 + alpha * (C[u] + C[v]) / 2 + beta * |C[u] - C[v]|)``, step 1 or
  sqrt(2); with ``allow_unknown`` the cost value of an unknown cell is ``unknown_cost``;
- line of sight: the classic Bresenham line, every cell passable, highest cost value
  <= theta, mean <= theta / 2 (and the corner rule on its diagonal steps).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable, Sequence

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components
from scipy.sparse.csgraph import dijkstra as scipy_dijkstra

SQRT2 = math.sqrt(2.0)
#: The 8 moves (drow, dcol).
MOVES = [(dr, dc) for dr in (-1, 0, 1) for dc in (-1, 0, 1) if (dr, dc) != (0, 0)]

Cell = tuple[int, int]


def edge_weight(alpha: float, beta: float, cu: float, cv: float, diagonal: bool) -> float:
    """The written edge formula."""
    step = SQRT2 if diagonal else 1.0
    return step * (1.0 + alpha * (cu + cv) / 2.0 + beta * abs(cu - cv))


def bresenham(a: Cell, b: Cell) -> list[Cell]:
    """Cells of the classic Bresenham line from ``a`` to ``b``, from its definition.

    Each integer step i in 0..D along the major axis (D = max(|dr|, |dc|)) gets one cell;
    the minor offset is i * minor / D rounded to the nearest integer, exact halves toward
    the start (the classic integer algorithm steps the minor axis only when its decision
    variable is > 0).
    """
    (r0, c0), (r1, c1) = (int(a[0]), int(a[1])), (int(b[0]), int(b[1]))
    dr, dc = r1 - r0, c1 - c0
    n = max(abs(dr), abs(dc))
    if n == 0:
        return [(r0, c0)]

    def rounded(num: int) -> int:  # num / n, rounded, halves toward zero; exact integers
        q, rem = divmod(abs(num), n)
        return (-1 if num < 0 else 1) * (q + (1 if 2 * rem > n else 0))

    return [(r0 + rounded(dr * i), c0 + rounded(dc * i)) for i in range(n + 1)]


def is_subsequence(sub: Sequence[Cell], seq: Sequence[Cell]) -> bool:
    it = iter(seq)
    return all(any(x == y for y in it) for x in sub)


def polyline_length(path: Iterable[Sequence[int]]) -> float:
    """Euclidean length [cells] of a polyline of cells."""
    cells = [(int(r), int(c)) for r, c in path]
    return sum(math.hypot(r1 - r0, c1 - c0) for (r0, c0), (r1, c1) in itertools.pairwise(cells))


class Reference:
    """The graph of one costmap under one cost model, in plain Python.

    Parameters
    ----------
    costmap : planners.Costmap (only ``.costs`` is read)
    model : planners.CostModel (only its five fields are read)
    """

    def __init__(self, costmap, model) -> None:
        grid = [[int(v) for v in row] for row in np.asarray(costmap.costs)]
        self.raw = grid
        self.h, self.w = len(grid), len(grid[0])
        self.alpha, self.beta = float(model.alpha), float(model.beta)
        self.corner_cutting = bool(model.corner_cutting)
        unknown_ok = bool(model.allow_unknown)
        self.ok = [[v < 253 or (v == 255 and unknown_ok) for v in row] for row in grid]
        self.val = [
            [float(model.unknown_cost) if (v == 255 and unknown_ok) else float(v) for v in row]
            for row in grid
        ]
        self._graph: csr_matrix | None = None

    # -- cells and moves ------------------------------------------------------------------
    def flat(self, cell: Sequence[int]) -> int:
        return int(cell[0]) * self.w + int(cell[1])

    def cell(self, flat: int) -> Cell:
        return divmod(int(flat), self.w)

    def inside(self, cell: Sequence[int]) -> bool:
        return 0 <= cell[0] < self.h and 0 <= cell[1] < self.w

    def passable(self, cell: Sequence[int]) -> bool:
        return self.inside(cell) and self.ok[cell[0]][cell[1]]

    def passable_cells(self) -> list[Cell]:
        return [(r, c) for r in range(self.h) for c in range(self.w) if self.ok[r][c]]

    def move_allowed(self, u: Cell, v: Cell) -> bool:
        """True when u -> v is one legal 8-connected move between passable cells."""
        dr, dc = v[0] - u[0], v[1] - u[1]
        if max(abs(dr), abs(dc)) != 1 or not self.passable(u) or not self.passable(v):
            return False
        if dr != 0 and dc != 0 and not self.corner_cutting:
            return self.ok[u[0] + dr][u[1]] and self.ok[u[0]][u[1] + dc]
        return True

    def weight(self, u: Cell, v: Cell) -> float:
        diagonal = u[0] != v[0] and u[1] != v[1]
        return edge_weight(self.alpha, self.beta, self.val[u[0]][u[1]], self.val[v[0]][v[1]],
                           diagonal)

    # -- the oracle -----------------------------------------------------------------------
    def graph(self) -> csr_matrix:
        """N x N csr graph (N = H * W, flat index r * W + c)."""
        if self._graph is None:
            rows: list[int] = []
            cols: list[int] = []
            data: list[float] = []
            for r in range(self.h):
                for c in range(self.w):
                    for dr, dc in MOVES:
                        v = (r + dr, c + dc)
                        if self.move_allowed((r, c), v):
                            rows.append(r * self.w + c)
                            cols.append(v[0] * self.w + v[1])
                            data.append(self.weight((r, c), v))
            n = self.h * self.w
            self._graph = csr_matrix(
                (np.array(data, dtype=np.float64), (np.array(rows, dtype=np.int64),
                                                    np.array(cols, dtype=np.int64))),
                shape=(n, n),
            )
        return self._graph

    def costs_from(self, sources: Sequence[Cell]) -> np.ndarray:
        """scipy's Dijkstra: shape (len(sources), H, W), inf where unreachable."""
        d = scipy_dijkstra(self.graph(), directed=True, indices=[self.flat(s) for s in sources])
        return np.atleast_2d(d).reshape(len(sources), self.h, self.w)

    def component_labels(self) -> np.ndarray:
        """(H, W) connected-component labels of the graph (impassable cells are singletons)."""
        return connected_components(self.graph(), directed=False)[1].reshape(self.h, self.w)

    # -- paths ----------------------------------------------------------------------------
    def path_cost(self, path: Iterable[Sequence[int]]) -> float:
        """Sum of the edge weights along ``path`` (pure Python; no validity check)."""
        cells = [(int(r), int(c)) for r, c in path]
        return sum(self.weight(u, v) for u, v in itertools.pairwise(cells))

    def path_problems(self, path, start: Sequence[int], goal: Sequence[int]) -> list[str]:
        """Everything wrong with ``path`` as a start-to-goal path; [] when valid."""
        cells = [(int(r), int(c)) for r, c in np.asarray(path).reshape(-1, 2).tolist()]
        if not cells:
            return ["path is empty"]
        bad = []
        if cells[0] != tuple(start):
            bad.append(f"path starts at {cells[0]}, not at the start {tuple(start)}")
        if cells[-1] != tuple(goal):
            bad.append(f"path ends at {cells[-1]}, not at the goal {tuple(goal)}")
        for i, cell in enumerate(cells):
            if not self.inside(cell):
                bad.append(f"path[{i}] = {cell} is outside the {self.h} x {self.w} grid")
            elif not self.passable(cell):
                bad.append(f"path[{i}] = {cell} is impassable (cost {self.raw[cell[0]][cell[1]]})")
        if not bad:
            for i, (u, v) in enumerate(itertools.pairwise(cells)):
                if not self.move_allowed(u, v):
                    bad.append(f"step {i}: {u} -> {v} is not an allowed move")
        return bad

    def assert_valid_path(self, path, start: Sequence[int], goal: Sequence[int]) -> None:
        problems = self.path_problems(path, start, goal)
        assert not problems, "invalid path:\n  " + "\n  ".join(problems[:10])

    # -- line of sight and smoothing ------------------------------------------------------
    def line_of_sight(self, a: Cell, b: Cell, threshold: float = 0.0) -> bool:
        """The thesis's line-of-sight test on the Bresenham line a -> b."""
        cells = bresenham(a, b)
        for cell in cells:
            if not self.passable(cell) or self.val[cell[0]][cell[1]] > threshold:
                return False
        if not all(self.move_allowed(u, v) for u, v in itertools.pairwise(cells)):
            return False
        return sum(self.val[r][c] for r, c in cells) <= threshold / 2.0 * len(cells)

    def smooth(self, path, threshold: float = 0.0) -> list[Cell]:
        """The greedy pass: from anchor A, drop B of A, B, C while A-C has line of sight."""
        cells = [(int(r), int(c)) for r, c in np.asarray(path).reshape(-1, 2).tolist()]
        if len(cells) <= 2:
            return cells
        keep = [cells[0]]
        for i in range(1, len(cells) - 1):
            if not self.line_of_sight(keep[-1], cells[i + 1], threshold):
                keep.append(cells[i])
        keep.append(cells[-1])
        return keep
