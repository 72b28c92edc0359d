"""The prepared search graph of a costmap under a cost model (private).

Built once per (costmap, cost model) and cached: flat cost values, the allowed-move bit
masks, connected components, and reusable search workspaces.
"""

from __future__ import annotations

import math
import threading
import time
import weakref
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage

from ._kernels.fields import dial_field, plain_cells
from ._kernels.search import STATUS_HEAP_FULL
from ._kernels.smoothing import chessboard_clearance
from .cost_model import CostModel
from .costmap import Costmap

# Direction d: (drow, dcol). Orthogonal first, then diagonal.
DIRECTIONS = np.array(
    [(-1, 0), (1, 0), (0, -1), (0, 1), (-1, -1), (-1, 1), (1, -1), (1, 1)], dtype=np.int64
)
STEPS = np.array([1.0] * 4 + [math.sqrt(2.0)] * 4, dtype=np.float64)


def move_masks(passable: NDArray[np.bool_], corner_cutting: bool) -> NDArray[np.uint8]:
    """uint8 grid: bit d set when the move in DIRECTIONS[d] is allowed from the cell."""
    h, w = passable.shape
    pad = np.zeros((h + 2, w + 2), dtype=bool)
    pad[1:-1, 1:-1] = passable

    def shifted(dr: int, dc: int) -> NDArray[np.bool_]:
        return pad[1 + dr : h + 1 + dr, 1 + dc : w + 1 + dc]

    masks = np.zeros((h, w), dtype=np.uint8)
    for d, (dr, dc) in enumerate(DIRECTIONS):
        ok = passable & shifted(dr, dc)
        if dr != 0 and dc != 0 and not corner_cutting:
            ok = ok & shifted(dr, 0) & shifted(0, dc)
        masks |= ok.astype(np.uint8) << np.uint8(d)
    return masks


class _PicklesWithoutLock:
    """Pickled without its ``lock`` (a lock cannot be pickled): a new one on unpickling
    (an env sent to a Ray or async vector-env worker)."""

    lock: threading.Lock

    def __getstate__(self) -> dict:
        return {**self.__dict__, "lock": None}

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self.lock = threading.Lock()


@dataclass
class Workspace(_PicklesWithoutLock):
    """Per-query arrays reused across queries; ``qid`` stamps make resets O(1)."""

    n: int
    qid: int = 0
    lock: threading.Lock = field(default_factory=threading.Lock)

    def __post_init__(self) -> None:
        n = self.n
        self.g = (np.empty(n), np.empty(n))
        self.par = (np.empty(n, np.int32), np.empty(n, np.int32))
        self.stamp = (np.zeros(n, np.int32), np.zeros(n, np.int32))
        self.closed = (np.zeros(n, np.int32), np.zeros(n, np.int32))
        self.pot = np.empty(n)
        self.pot_stamp = np.zeros(n, np.int32)
        self.pot2 = np.empty(n)
        self.heap_capacity = 0
        self.grow_heaps(4 * n + 64)

    def grow_heaps(self, capacity: int) -> None:
        self.heap_capacity = capacity
        self.heap_keys = (np.empty(capacity), np.empty(capacity))
        self.heap_vals = (np.empty(capacity, np.int32), np.empty(capacity, np.int32))

    def next_qid(self) -> int:
        self.qid += 1
        if self.qid >= 2**31 - 1:
            for a in (*self.stamp, *self.closed, self.pot_stamp):
                a.fill(0)
            self.qid = 1
        return self.qid


_LOCAL = threading.local()


@contextmanager
def own_workspace(graph: GridGraph, workspace: Workspace) -> Iterator[None]:
    """Queries on ``graph`` from this thread use ``workspace`` inside the block."""
    own = getattr(_LOCAL, "workspaces", None)
    if own is None:
        own = _LOCAL.workspaces = {}
    own[graph] = workspace
    try:
        yield
    finally:
        del own[graph]


class GridGraph(_PicklesWithoutLock):
    """Flat arrays of a costmap's 8-connected graph under one cost model.

    It holds no reference to its costmap: the cache is keyed weakly on the costmap, so the
    graph (and its landmark tables) go when the costmap goes.
    """

    def __init__(self, costmap: Costmap, model: CostModel) -> None:
        self.model = model
        h, w = costmap.shape
        self.shape = (h, w)
        self.width = w
        self.n = h * w
        self.passable = model.passable(costmap)
        self.passable_flat = self.passable.ravel()
        self.cval = model.cell_values(costmap).ravel()
        self.nbr = move_masks(self.passable, model.corner_cutting).ravel()
        self.offsets = DIRECTIONS[:, 0] * w + DIRECTIONS[:, 1]
        self.steps = STEPS
        # Without corner cutting, 8-connected moves connect exactly the 4-connected regions.
        structure = np.ones((3, 3), bool) if model.corner_cutting else None
        labels, count = ndimage.label(self.passable, structure=structure)
        self.labels = labels.ravel()
        self.n_components = int(count)
        self._workspace: Workspace | None = None
        self._pool: list[Workspace] = []
        self._sight: tuple | None = None
        self.mutable = False
        self.landmarks: dict[tuple, object] = {}
        self.lock = threading.Lock()

    def mutable_copy(self) -> GridGraph:
        """A graph with its own arrays and workspace, to be edited in place (no labels:
        connectivity is left to the search)."""
        g = GridGraph.__new__(GridGraph)
        g.model, g.shape, g.width, g.n = self.model, self.shape, self.width, self.n
        g.passable_flat = self.passable_flat.copy()
        g.passable = g.passable_flat.reshape(self.shape)
        g.cval = self.cval.copy()
        g.nbr = self.nbr.copy()
        g.offsets, g.steps = self.offsets, self.steps
        g.labels = None
        g.n_components = self.n_components
        g._workspace = None
        g._pool = []
        g._sight = None
        g.mutable = True
        g.landmarks = {}
        g.lock = threading.Lock()
        return g

    @property
    def workspace(self) -> Workspace:
        """The workspace queries on this graph use: the thread's own while
        :func:`own_workspace` holds one for it, else the graph's shared one."""
        own = getattr(_LOCAL, "workspaces", None)
        if own is not None and self in own:
            return own[self]
        if self._workspace is None:
            self._workspace = Workspace(self.n)
        return self._workspace

    def workspace_pool(self, count: int) -> list[Workspace]:
        """``count`` workspaces for concurrent queries (kept for later batches)."""
        with self.lock:
            while len(self._pool) < count:
                self._pool.append(Workspace(self.n))
            return self._pool[:count]

    @property
    def clear_table(self) -> NDArray[np.int32] | None:
        """Summed-area table (int32[H + 1, W + 1]) of the cells that are impassable or cost
        more than 0, for the smoothing's fast line-of-sight accept; None on a mutable copy,
        whose cells change under it."""
        tables = self.sight_tables
        return None if tables is None else tables[0]

    @property
    def sight_tables(
        self,
    ) -> tuple[NDArray[np.int32], NDArray[np.uint8], NDArray[np.int16]] | None:
        """What the smoothing reads besides the graph: :attr:`clear_table`; the flat uint8
        mask of the passable cost-0 cells; and each cell's Chebyshev distance to the
        nearest other cell (``chessboard_clearance``). Built on first use; None on a
        mutable copy."""
        if self.mutable:
            return None
        if self._sight is None:
            blocked = ~self.passable | (self.cval.reshape(self.shape) != 0.0)
            table = np.zeros((self.shape[0] + 1, self.shape[1] + 1), np.int32)
            np.cumsum(np.cumsum(blocked, axis=0, dtype=np.int32), axis=1, out=table[1:, 1:])
            zero = (~blocked).ravel().astype(np.uint8)
            self._sight = (table, zero, chessboard_clearance(zero, *self.shape))
        return self._sight

    def largest_component(self) -> int:
        """Label of the largest connected region (0 if nothing is passable)."""
        if self.n_components == 0:
            return 0
        counts = np.bincount(self.labels, minlength=self.n_components + 1)
        counts[0] = 0
        return int(np.argmax(counts))


_CACHE: weakref.WeakKeyDictionary[Costmap, dict[CostModel, GridGraph]] = weakref.WeakKeyDictionary()
_CACHE_LOCK = threading.Lock()


def graph_for(costmap: Costmap, model: CostModel) -> GridGraph:
    """The cached graph of ``costmap`` under ``model`` (built on first use)."""
    return graph_and_seconds(costmap, model)[0]


def graph_and_seconds(costmap: Costmap, model: CostModel) -> tuple[GridGraph, float]:
    """:func:`graph_for`, and the seconds this call spent building it (0 when cached)."""
    with _CACHE_LOCK:
        per_map = _CACHE.get(costmap)
        if per_map is None:
            per_map = _CACHE[costmap] = {}
        g = per_map.get(model)
        if g is not None:
            return g, 0.0
        t0 = time.perf_counter()
        g = per_map[model] = GridGraph(costmap, model)
        return g, time.perf_counter() - t0


def plain_of(graph: GridGraph) -> NDArray[np.uint8]:
    """uint8[N]: 1 on the cells whose 8 moves are all allowed and weigh their step length
    (the cost field's fast case), for the graph as it is now."""
    m = graph.model
    return plain_cells(graph.cval, graph.nbr, graph.width, m.alpha, m.beta)


class FieldBuffers:
    """The bucket queue of :func:`cost_field`, kept between fields of one graph (one per
    thread): a field of 600 x 1000 cells would otherwise allocate and fault in 10 MB; and
    the cells whose moves all weigh their step (``plain``, shared by the threads)."""

    def __init__(self, graph: GridGraph, plain: NDArray[np.uint8] | None = None) -> None:
        model = graph.model
        cmax = float(graph.cval[graph.passable_flat].max()) if graph.n_components else 0.0
        widest = math.sqrt(2.0) * (1.0 + model.alpha * cmax + model.beta * cmax)
        self.nbuckets = int(widest) + 2
        self.head = np.empty(self.nbuckets, np.int32)
        self.plain = plain if plain is not None else plain_of(graph)
        self.farthest = (0, -1.0)
        # (cell, next) pairs; a cell is queued about 1.3 times per field on warehouse maps
        self.grow(15 * graph.n // 8 + 64)

    def grow(self, cap: int) -> None:
        self.entries = np.empty(2 * cap, np.int32)


_NO_NEAREST = np.empty(0)


def cost_field(
    graph: GridGraph,
    sources: NDArray[np.int64],
    out: NDArray[np.float64] | None = None,
    buffers: FieldBuffers | None = None,
    nearest: NDArray[np.float64] | None = None,
) -> NDArray[np.float64]:
    """Flat float64 cost from the nearest of ``sources`` (flat cells) to every cell; inf if none.

    Written into ``out`` (float64[N], contiguous) when given, with the queue of ``buffers``
    when given (built for this graph as it is now: a mutable graph edited since needs new
    ones). With ``nearest`` (float64[N]) it is lowered to the field in place, and
    ``buffers.farthest`` is set to its largest finite value on the cells reached and the
    cell that holds it (lowest on ties; -1.0 when nothing was reached).
    """
    model = graph.model
    buf = FieldBuffers(graph) if buffers is None else buffers
    dist = np.empty(graph.n) if out is None else out
    while True:
        _, status, far, best = dial_field(
            graph.cval,
            graph.nbr,
            buf.plain,
            graph.offsets,
            graph.steps,
            model.alpha,
            model.beta,
            sources,
            dist,
            buf.nbuckets,
            buf.head,
            buf.entries,
            _NO_NEAREST if nearest is None else nearest,
        )
        if status != STATUS_HEAP_FULL:
            buf.farthest = (int(far), float(best))
            return dist
        buf.grow(buf.entries.shape[0])  # twice the pairs
