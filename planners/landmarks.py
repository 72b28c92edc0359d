"""Landmark tables for MLB A*: exact cost from a few landmarks to every cell.

Computed once per costmap and cost model (Dijkstra from each landmark), reused by every
query, and savable to a ``.npz`` file so the preprocessing can be skipped. The table is
stored cell-major, shape (H * W, L) float64, so one heuristic evaluation reads one
contiguous row.
"""

from __future__ import annotations

import hashlib
import math
import os
import time
import zipfile
from collections.abc import Iterator
from concurrent.futures import Future, ThreadPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import ndimage

from . import _graph
from ._kernels.coverage import greedy_cover
from ._kernels.fields import write_columns, write_columns_below
from ._threads import on_threads
from .cost_model import CostModel
from .costmap import LETHAL, Costmap
from .errors import CostmapError, LandmarkError
from .files import write_atomic

__all__ = ["STRATEGIES", "Landmarks", "distance_fields"]

STRATEGIES = ("sectors", "farthest", "thesis", "coverage", "hybrid")
#: The ``"hybrid"`` selection: this many sector landmarks, then farthest-point ones.
HYBRID_SECTORS = 16
#: The ``"coverage"`` selection: seeded random pairs it covers, and the size [cells] of the
#: coarse copy of the graph it measures them on.
COVER_PAIRS = 50
COVER_CELLS = 10_000
_FORMAT_VERSION = 3  # 3: float32 tables and their scales; 2: a checksum; 1 still loads
_READABLE_VERSIONS = (1, 2, 3)


class TableBudgetError(LandmarkError):
    """The landmark tables would need more memory than :attr:`Landmarks.budget_bytes`."""


def _checksum(cells: NDArray[np.int64], table: NDArray[np.floating],
              scale: NDArray[np.float64] | None = None) -> str:
    """BLAKE2b of the landmark cells, the table's values and (version 3) the scales."""
    h = hashlib.blake2b(digest_size=16)
    h.update(np.ascontiguousarray(cells, dtype="<i8").tobytes())
    h.update(np.ascontiguousarray(table, dtype="<f4" if table.dtype == np.float32
                                  else "<f8").data)
    if scale is not None:
        h.update(np.ascontiguousarray(scale, dtype="<f8").tobytes())
    return h.hexdigest()


#: Fields computed before they are written to a table together, per thread: each table
#: row then gets a run of this many values at once (column by column, a 600 x 1000 table of
#: 48 landmarks was rewritten 48 times over, 1.1 s of a 2.9 s build).
BLOCK_PER_THREAD = 4


def table_scale(field: NDArray[np.float64]) -> float:
    """The factor a float32 table column is stored at: 1 - 4 ulp of its largest finite
    cost (in float32). Rounded down, the entries are then at most that factor times their
    cost, and the bound of two entries, |A_v - A_t|, errs by less than the 1 - factor
    that it gives up on every cost >= 1 (each move weighs >= 1): it stays a lower bound,
    and consistent, in float32 arithmetic as in float64."""
    top = float(np.max(field, initial=0.0, where=np.isfinite(field)))
    return 1.0 - 4.0 * float(np.spacing(np.float32(top)))


class _TableWriter:
    """Writes blocks of fields into columns of a cell-major table (float64 as they are,
    float32 scaled by :func:`table_scale` and rounded down), recording the scales."""

    def __init__(self, table: NDArray[np.floating], scale: NDArray[np.float64]) -> None:
        self.table = table
        self.scale = scale

    def write(self, block: NDArray[np.float64], count: int, col: int) -> None:
        if self.table.dtype == np.float32:
            sc = np.array([table_scale(block[j]) for j in range(count)])
            self.scale[col:col + count] = sc
            write_columns_below(block, count, self.table, col, sc)
        else:
            write_columns(block, count, self.table, col)


class _Rows:
    """Rows to compute fields into, written to table columns ``col``, ``col + 1``, ... a
    block at a time. With two or more workers there are two blocks, and a full one is
    written on a thread of its own while the next one fills (the sequential fields of a
    farthest-point selection). Memory: :data:`BLOCK_PER_THREAD` rows per worker."""

    def __init__(self, graph: _graph.GridGraph, count: int, workers: int,
                 writer: _TableWriter, col: int) -> None:
        size = max(1, min(count, BLOCK_PER_THREAD * workers))
        parts = 2 if workers > 1 and size > 1 else 1
        self.blocks = [np.empty((size // parts, graph.n)) for _ in range(parts)]
        self.pending: list[Future[None] | None] = [None] * parts
        self.pool = ThreadPoolExecutor(max_workers=1) if parts > 1 else None
        self.writer, self.col, self.cur, self.used, self.written = writer, col, 0, 0, 0

    def next(self) -> NDArray[np.float64]:
        """The row for the next field (after that block's last write has finished)."""
        wait = self.pending[self.cur]
        if self.used == 0 and wait is not None:
            wait.result()
            self.pending[self.cur] = None
        return self.blocks[self.cur][self.used]

    def filled(self) -> None:
        """The row from :meth:`next` holds its field."""
        self.used += 1
        if self.used == self.blocks[self.cur].shape[0]:
            self._write()

    def _write(self) -> None:
        if self.used:
            args = (self.blocks[self.cur], self.used, self.col)
            if self.pool is None:
                self.writer.write(*args)
            else:
                self.pending[self.cur] = self.pool.submit(self.writer.write, *args)
            self.col += self.used
            self.written += self.used
            self.used, self.cur = 0, (self.cur + 1) % len(self.blocks)

    def close(self) -> int:
        """Write what is left, wait for every write; return the number of fields written."""
        self._write()
        for wait in self.pending:
            if wait is not None:
                wait.result()
        if self.pool is not None:
            self.pool.shutdown()
        return self.written


def _block_rows(graph: _graph.GridGraph, count: int, workers: int) -> NDArray[np.float64]:
    return np.empty((max(1, min(count, BLOCK_PER_THREAD * workers)), graph.n))


def distance_fields(
    graph: _graph.GridGraph,
    sources: list[int],
    threads: int | None = None,
    out: NDArray[np.floating] | None = None,
    columns: list[int] | None = None,
    scale: NDArray[np.float64] | None = None,
    plain: NDArray[np.uint8] | None = None,
) -> NDArray[np.floating]:
    """Single-source cost fields on threads, one per source: rows of a new
    (len(sources), N) array; or, with ``out`` a cell-major (N, L) table, written into its
    ``columns`` (default 0, 1, ...; consecutive), a block of fields at a time, so no second
    copy of the table is held. A float32 ``out`` gets each column scaled by
    :func:`table_scale` (recorded in ``scale``) and rounded down."""
    if threads is None:
        threads = os.cpu_count() or 1
    workers = max(1, min(int(threads), max(1, len(sources))))
    if plain is None and sources:
        plain = _graph.plain_of(graph)
    if out is None:
        out = np.empty((len(sources), graph.n))
        _fields_into(graph, sources, list(out), workers, plain)
        return out
    cols = list(range(len(sources))) if columns is None else columns
    if cols and cols != list(range(cols[0], cols[0] + len(cols))):
        raise ValueError(f"columns must be consecutive, got {cols}")
    writer = _TableWriter(out, np.ones(out.shape[1]) if scale is None else scale)
    block = _block_rows(graph, len(sources), workers)
    for first in range(0, len(sources), block.shape[0]):
        part = sources[first:first + block.shape[0]]
        _fields_into(graph, part, list(block[: len(part)]), workers, plain)
        writer.write(block, len(part), cols[first])
    return out


def _fields_into(graph: _graph.GridGraph, sources: list[int], rows: list[NDArray[np.float64]],
                 workers: int, plain: NDArray[np.uint8] | None) -> None:
    """rows[k] = the cost field of sources[k], on up to ``workers`` threads."""
    if not sources:
        return

    def work(jobs: Iterator[int], _thread: int) -> None:
        buffers = _graph.FieldBuffers(graph, plain)  # one queue per thread, reused
        for k in jobs:
            _graph.cost_field(graph, np.array([sources[k]], dtype=np.int64), rows[k], buffers)

    on_threads(len(sources), max(1, min(workers, len(sources))), work)


def _snap(graph: _graph.GridGraph, cells: list[tuple[int, int]]) -> list[int]:
    """Nearest cell of the largest connected region to each cell (Euclidean); flat, unique."""
    main = graph.labels.reshape(graph.shape) == graph.largest_component()
    _, (ri, ci) = ndimage.distance_transform_edt(~main, return_indices=True)
    out: list[int] = []
    for r, c in cells:
        f = int(ri[r, c]) * graph.width + int(ci[r, c])
        if f not in out:
            out.append(f)
    return out


def _select(
    graph: _graph.GridGraph, count: int, strategy: str, threads: int | None,
    writer: _TableWriter, costs: NDArray[np.uint8], plain: NDArray[np.uint8],
) -> tuple[list[int], int]:
    """Landmark cells (flat), and how many of them (the first ``done``) selection has
    already written their fields for, into those columns of the writer's table."""
    h, w = graph.shape
    if strategy == "thesis":
        return _snap(graph, [(0, 0), (0, w - 1), (h - 1, 0), (h - 1, w - 1), (h // 2, w // 2)]), 0
    centre = _snap(graph, [(h // 2, w // 2)])[0]
    buffers = _graph.FieldBuffers(graph, plain)
    f0 = _graph.cost_field(graph, np.array([centre], dtype=np.int64), buffers=buffers)
    reach = np.flatnonzero(np.isfinite(f0))
    chosen: list[int] = []
    done = 0
    if strategy in ("sectors", "coverage", "hybrid"):
        # "coverage": two thirds by sectors, the rest by cover
        sectors = (count if strategy == "sectors" else min(count, HYBRID_SECTORS)
                   if strategy == "hybrid" else max(1, (2 * count) // 3))
        r0, c0 = divmod(centre, w)
        rr, cc = np.divmod(reach, w)
        ang = np.arctan2(rr - r0, cc - c0)
        sector = np.floor((ang + np.pi) / (2 * np.pi) * sectors).astype(np.int64) % sectors
        fr = f0[reach]
        for k in range(sectors):
            sel = np.flatnonzero(sector == k)
            if len(sel) == 0:
                continue
            cand = int(reach[sel[np.argmax(fr[sel])]])
            if cand not in chosen:
                chosen.append(cand)
    if strategy == "coverage":
        _cover(graph, costs, centre, reach, chosen, count, threads)
    # Farthest-point selection for "farthest", and to fill sectors that came up empty.
    # mind: cost from the nearest landmark so far (from the centre before the first one).
    if len(chosen) < count:
        workers = max(1, min(int(threads) if threads else os.cpu_count() or 1, count))
        if chosen:
            mind = np.full(graph.n, np.inf)
            block = _block_rows(graph, len(chosen), workers)
            for first in range(0, len(chosen), block.shape[0]):
                part = chosen[first:first + block.shape[0]]
                _fields_into(graph, part, list(block[: len(part)]), workers, plain)
                for j in range(len(part)):
                    np.minimum(mind, block[j], out=mind)
                writer.write(block, len(part), first)
            done = len(chosen)
        else:
            mind = f0  # f0 itself is not read again
        m = np.where(np.isfinite(mind), mind, -1.0)
        cand = int(np.argmax(m))
        best = float(m[cand])
        rows = _Rows(graph, count - len(chosen), workers, writer, done)
        while len(chosen) < min(count, len(reach)) and best > 0.0:
            chosen.append(int(cand))
            _graph.cost_field(graph, np.array([cand], dtype=np.int64), rows.next(), buffers,
                              nearest=mind)
            cand, best = buffers.farthest
            rows.filled()
        done += rows.close()
    if not chosen:  # nothing is farther than the centre (a one-cell region)
        chosen.append(centre)
        writer.write(f0[None, :], 1, 0)
        done = 1
    return chosen, done


def _cover(graph: _graph.GridGraph, costs: NDArray[np.uint8], centre: int,
           reach: NDArray[np.int64], chosen: list[int], count: int,
           threads: int | None) -> None:
    """Append to ``chosen`` (up to ``count``) the cells whose bounds best cover
    :data:`COVER_PAIRS` seeded random pairs, greedily.

    The pairs and the candidates are measured on a coarse copy of the graph: blocks of
    f x f cells (f chosen for about :data:`COVER_CELLS` blocks), passable where one of their
    cells is reachable, at the cheapest cost of those cells. The selection needs no exact
    cost; the tables of the cells it picks are exact.
    """
    h, w = graph.shape
    f = max(1, math.ceil(math.sqrt(graph.n / COVER_CELLS)))
    hb, wb = -(-h // f), -(-w // f)
    ok = np.zeros(hb * f * wb * f, bool).reshape(hb * f, wb * f)
    ok.ravel()[(reach // w) * (wb * f) + reach % w] = True
    padded = np.full(ok.shape, LETHAL, np.uint8)
    padded[:h, :w] = costs
    padded[~ok] = LETHAL
    blocks = padded.reshape(hb, f, wb, f).min(axis=(1, 3))
    coarse = _graph.GridGraph(Costmap(blocks), graph.model)

    def block(cell: int) -> int:
        return (cell // w // f) * wb + (cell % w) // f

    free = np.flatnonzero(coarse.labels == coarse.labels[block(centre)])
    ends = np.random.default_rng(0).choice(free, 2 * COVER_PAIRS)
    fields = distance_fields(coarse, [int(e) for e in ends], threads)
    dist = fields[np.arange(COVER_PAIRS), ends[COVER_PAIRS:]]
    da = np.ascontiguousarray(fields[:COVER_PAIRS, free].T)
    db = np.ascontiguousarray(fields[COVER_PAIRS:, free].T)
    forced = np.searchsorted(free, [block(c) for c in chosen]).astype(np.int64)
    forced = forced[(forced < free.size) & (free[np.minimum(forced, free.size - 1)]
                                            == np.array([block(c) for c in chosen]))]
    for pick in greedy_cover(da, db, dist, forced, count - len(chosen)):
        if pick < 0:
            break
        br, bc = divmod(int(free[pick]), wb)
        sub = ok[br * f:(br + 1) * f, bc * f:(bc + 1) * f]
        rr, cc = np.nonzero(sub)
        k = int(np.argmin((rr - (f - 1) / 2) ** 2 + (cc - (f - 1) / 2) ** 2))
        cell = (br * f + int(rr[k])) * w + bc * f + int(cc[k])
        if cell not in chosen:
            chosen.append(cell)


class Landmarks:
    """Exact cost tables from landmark cells to every cell, for one costmap and cost model.

    Build with :meth:`build`, or :meth:`load` a saved file. ``mlb_astar`` builds (and
    caches per costmap object) the default tables when none are given.

    Attributes
    ----------
    cells : ndarray of int64, shape (L, 2)
        Landmark cells ``(row, col)``.
    table : ndarray of float64 or float32, shape (H * W, L)
        ``table[r * W + c, k]`` is the cost between landmark k and cell (r, c); inf where
        unreachable. Read-only. A float32 table holds ``scale[k]`` times the cost, rounded
        down (see :meth:`build`'s ``dtype``).
    scale : ndarray of float64, shape (L,)
        The factor each column is stored at: 1 in a float64 table, just below 1 in a
        float32 one.
    strategy : str
        How the cells were chosen.
    seconds : float
        Build time [s] (selection and tables).
    """

    def __init__(
        self,
        cells: NDArray[np.int64],
        table: NDArray[np.floating],
        *,
        scale: ArrayLike | None = None,
        shape: tuple[int, int],
        model: CostModel,
        fingerprint: str,
        strategy: str,
        seconds: float = 0.0,
    ) -> None:
        self.cells = np.asarray(cells, dtype=np.int64).reshape(-1, 2)
        t = np.asarray(table)
        # float64, or float32 (typed loosely: the kernels take either)
        self.table: NDArray[Any] = np.ascontiguousarray(
            t, dtype=np.float32 if t.dtype == np.float32 else np.float64)
        self.table.flags.writeable = False
        self.scale = (np.ones(self.table.shape[1]) if scale is None
                      else np.asarray(scale, dtype=np.float64).reshape(-1))
        if self.scale.shape != (self.table.shape[1],) or not (
                (self.scale > 0.5) & (self.scale <= 1.0)).all():
            raise LandmarkError(f"scale must be {self.table.shape[1]} factors in (0.5, 1], "
                                f"got {self.scale!r}")
        if self.table.dtype == np.float64 and not (self.scale == 1.0).all():
            raise LandmarkError("a float64 table is stored at scale 1")
        self.shape = (int(shape[0]), int(shape[1]))
        self.model = model
        self.fingerprint = fingerprint
        self.strategy = strategy
        self.seconds = float(seconds)

    #: Largest memory [bytes] :meth:`build` may use for the tables (2 GiB); set it on the
    #: class (``planners.Landmarks.budget_bytes = 8 * 2**30``) or pass ``budget_bytes``.
    budget_bytes: int = 2 * 2**30

    def __repr__(self) -> str:
        return (
            f"Landmarks(count={self.count}, strategy={self.strategy!r}, shape={self.shape}, "
            f"{self.nbytes / 2**20:.1f} MiB)"
        )

    @property
    def count(self) -> int:
        """Number of landmarks L."""
        return int(self.cells.shape[0])

    @property
    def nbytes(self) -> int:
        """Memory of the table [bytes]: 8 (float64) or 4 (float32) x cells x landmarks."""
        return int(self.table.nbytes)

    @classmethod
    def build(
        cls,
        costmap: Costmap,
        cost_model: CostModel | None = None,
        *,
        count: int = 16,
        strategy: str = "sectors",
        cells: ArrayLike | None = None,
        threads: int | None = None,
        budget_bytes: int | None = None,
        dtype: str = "float64",
    ) -> Landmarks:
        """Select landmarks and compute their tables.

        Parameters
        ----------
        costmap : Costmap
        cost_model : CostModel, optional
            Default ``CostModel.thesis()``.
        count : int
            Number of landmarks for every strategy but ``"thesis"``
            (default 16).
        strategy : {"sectors", "farthest", "thesis", "coverage", "hybrid"}
            ``"sectors"``: the cell farthest (by path cost) from the centre in each of
            ``count`` angle sectors around it. ``"farthest"``: farthest-point selection by
            path cost. ``"hybrid"`` (``mlb_astar``'s default, 48): the first
            :data:`HYBRID_SECTORS` by sectors, the rest farthest-point from them.
            ``"coverage"``: two thirds of ``count`` by sectors, then, greedily,
            the cells whose bounds cover best :data:`COVER_PAIRS` seeded random pairs
            (measured on a coarse copy of the graph): landmarks inside the aisles of racks
            that run wall to wall, which boundary landmarks bound poorly.
            ``"thesis"``: the four corners and the centre, each snapped to the
            nearest cell of the largest connected region.
        cells : array_like of int, shape (L, 2), optional
            Explicit landmark cells (overrides ``strategy``); each must be passable.
        threads : int, optional
            Threads for the Dijkstra runs (default: all cores).
        budget_bytes : int, optional
            Memory allowed for the build [bytes], default :attr:`budget_bytes` (2 GiB).
            The need is estimated before anything is built: the table, 8 (or 4) bytes per
            cell and landmark (written in place, a block of columns at a time), and the
            working arrays, 8 bytes per cell times 2 + 6 per thread (the centre's and the
            nearest landmark's fields; per thread a block of 4 fields, and its bucket
            queue with the plain-cell flags).
            Past the budget a :class:`TableBudgetError` names the size and the options.
        dtype : {"float64", "float32"}
            The table's type. float32 halves the memory: column k holds
            ``scale[k] * cost`` rounded down, ``scale[k] = 1 - 4 ulp`` of its largest
            cost (:func:`table_scale`, about 1 - 1e-3 at 600 x 1000), so the bounds
            stay lower bounds and consistent and MLB A* stays exact; they are that much
            looser.

        Examples
        --------
        >>> import numpy as np
        >>> from planners import Costmap
        >>> cm = Costmap.from_occupancy(np.zeros((40, 60), bool))
        >>> Landmarks.build(cm, count=4).table.shape
        (2400, 4)
        """
        if not isinstance(costmap, Costmap):
            raise CostmapError(f"costmap must be a planners.Costmap, got {type(costmap).__name__}")
        model = cost_model if cost_model is not None else CostModel.thesis()
        if not isinstance(model, CostModel):
            raise CostmapError(f"cost_model must be a CostModel, got {type(model).__name__}")
        if dtype not in ("float64", "float32"):
            raise LandmarkError(f"dtype must be 'float64' or 'float32', got {dtype!r}")
        _check_budget(costmap, count, cells, cls.budget_bytes if budget_bytes is None
                      else budget_bytes, threads, np.dtype(dtype).itemsize)
        t0 = time.perf_counter()
        graph = _graph.graph_for(costmap, model)
        if graph.n_components == 0:
            raise LandmarkError("the costmap has no passable cell to place a landmark on")
        plain = _graph.plain_of(graph)
        done = 0
        if cells is not None:
            rc = np.asarray(cells)
            if (
                rc.ndim != 2
                or rc.shape[1] != 2
                or rc.shape[0] < 1
                or not np.issubdtype(rc.dtype, np.integer)
            ):
                raise LandmarkError(
                    f"cells must be an (L, 2) integer array, got {rc.shape} {rc.dtype}"
                )
            h, w = graph.shape
            flat: list[int] = []
            for r, c in rc.tolist():
                if not (0 <= r < h and 0 <= c < w) or not graph.passable[r, c]:
                    raise LandmarkError(
                        f"landmark cell ({r}, {c}) is outside the grid or impassable"
                    )
                flat.append(r * w + c)
            strategy = "explicit"
            table = np.empty((graph.n, len(flat)), np.dtype(dtype))
            scale = np.ones(len(flat))
        else:
            if strategy not in STRATEGIES:
                raise LandmarkError(
                    f"unknown landmark strategy {strategy!r}; choose one of {STRATEGIES}"
                )
            if isinstance(count, bool) or not isinstance(count, (int, np.integer)) or count < 1:
                raise LandmarkError(f"count must be an int >= 1, got {count!r}")
            # one cell-major table, written column by column: no second copy is held
            table = np.empty((graph.n, 5 if strategy == "thesis" else int(count)),
                             np.dtype(dtype))
            scale = np.ones(table.shape[1])
            flat, done = _select(graph, int(count), strategy, threads,
                                 _TableWriter(table, scale), costmap.costs, plain)
            if len(flat) < table.shape[1]:  # fewer distinct landmarks than asked for
                table = np.ascontiguousarray(table[:, : len(flat)])
            scale = scale[: len(flat)]
        distance_fields(graph, flat[done:], threads, out=table,
                        columns=list(range(done, len(flat))), scale=scale, plain=plain)
        rc_out = np.array([divmod(f, graph.width) for f in flat], dtype=np.int64)
        return cls(
            rc_out,
            table,
            scale=scale,
            shape=graph.shape,
            model=model,
            fingerprint=costmap.fingerprint(),
            strategy=strategy,
            seconds=time.perf_counter() - t0,
        )

    def check(self, costmap: Costmap, model: CostModel) -> None:
        """Raise LandmarkError unless these tables belong to ``costmap`` under ``model``."""
        if self.shape != costmap.shape:
            raise LandmarkError(
                f"landmarks are for a {self.shape} grid, the costmap is {costmap.shape}"
            )
        if self.model != model:
            raise LandmarkError(f"landmarks were built for {self.model}, the query uses {model}")
        if self.fingerprint != costmap.fingerprint():
            raise LandmarkError("landmarks were built for a costmap with other costs")

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write the tables to a ``.npz`` file (written to a temporary name, then renamed)."""
        p = Path(path)
        if p.suffix != ".npz":
            p = p.with_suffix(p.suffix + ".npz")
        m = self.model
        return write_atomic(p, lambda fh: np.savez(
                fh,
                version=_FORMAT_VERSION,
                cells=self.cells,
                table=self.table,
                scale=self.scale,
                shape=np.array(self.shape),
                fingerprint=np.array(self.fingerprint),
                strategy=np.array(self.strategy),
                model=np.array(
                    [m.alpha, m.beta, m.corner_cutting, m.allow_unknown, m.unknown_cost],
                    dtype=np.float64,
                ),
                checksum=np.array(_checksum(self.cells, self.table, self.scale)),
            ))  # a full disk, an interrupt: no partial file left behind

    @classmethod
    def load(
        cls, path: str | os.PathLike[str], costmap: Costmap, cost_model: CostModel | None = None
    ) -> Landmarks:
        """Read tables saved by :meth:`save` and check they fit ``costmap`` and ``cost_model``."""
        model = cost_model if cost_model is not None else CostModel.thesis()
        try:
            with np.load(path, allow_pickle=False) as z:
                version = int(z["version"])
                if version not in _READABLE_VERSIONS:
                    raise LandmarkError(
                        f"{path}: landmark file version {version} is not supported"
                    )
                checksum = str(z["checksum"]) if version >= 2 else None
                mv = z["model"]
                saved = CostModel(
                    alpha=float(mv[0]),
                    beta=float(mv[1]),
                    corner_cutting=bool(mv[2]),
                    allow_unknown=bool(mv[3]),
                    unknown_cost=int(mv[4]),
                )
                lm = cls(
                    z["cells"],
                    z["table"],
                    scale=z["scale"] if version >= 3 else None,
                    shape=tuple(z["shape"].tolist()),
                    model=saved,
                    fingerprint=str(z["fingerprint"]),
                    strategy=str(z["strategy"]),
                )
        except LandmarkError:
            raise
        except (
            OSError,
            KeyError,
            ValueError,
            IndexError,
            TypeError,
            EOFError,
            zipfile.BadZipFile,
        ) as e:
            raise LandmarkError(f"{path}: not a readable landmark file ({e})") from e
        if lm.table.shape != (lm.shape[0] * lm.shape[1], lm.count):
            raise LandmarkError(f"{path}: table shape {lm.table.shape} does not match its grid")
        lm.check(costmap, model)
        _check_values(path, lm, costmap, model, checksum, version)
        return lm


#: Working arrays of a build, in units of 8 bytes per cell: 2, plus this many per thread
#: (a block of :data:`BLOCK_PER_THREAD` fields, and the queue: 1.875 cell pairs of int32
#: per cell, with the 1-byte plain-cell flags 2 units).
_WORK_PER_THREAD = BLOCK_PER_THREAD + 2


def _check_budget(costmap: Costmap, count: object, cells: ArrayLike | None,
                  budget: int, threads: int | None, itemsize: int = 8) -> None:
    """Refuse, before building, tables that need more than ``budget`` bytes."""
    if isinstance(budget, bool) or not isinstance(budget, (int, np.integer)) or budget < 1:
        raise LandmarkError(f"budget_bytes must be an int >= 1, got {budget!r}")
    n_lm = (np.asarray(cells).reshape(-1, 2).shape[0] if cells is not None
            else int(count) if isinstance(count, (int, np.integer)) else 0)
    n_lm = max(n_lm, 1)
    workers = max(1, min(int(threads) if threads else os.cpu_count() or 1, n_lm))
    unit = 8 * int(costmap.costs.size)  # one float64 per cell
    work = 2 + _WORK_PER_THREAD * workers
    tables = int(costmap.costs.size) * itemsize * n_lm
    need = tables + unit * work
    if need > budget:
        h, w = costmap.shape
        fit = max(0, (budget - unit * work) // (int(costmap.costs.size) * itemsize))
        raise TableBudgetError(
            f"landmark tables for {n_lm} landmarks on a {h} x {w} grid need about "
            f"{need / 2**30:.2f} GiB ({tables / 2**30:.2f} GiB of tables and "
            f"{unit * work / 2**30:.2f} GiB of working arrays on {workers} thread(s)), above "
            f"the budget of {budget / 2**30:.2f} GiB; use fewer landmarks "
            f"(Landmarks.build(count=...); {fit} fit), the 'astar' planner (no tables), or "
            f"raise planners.Landmarks.budget_bytes"
        )


def _check_values(path: object, lm: Landmarks, costmap: Costmap, model: CostModel,
                  checksum: str | None, version: int = _FORMAT_VERSION) -> None:
    """A loaded table must be what :meth:`Landmarks.build` writes: the saved checksum,
    no NaN, no negative value, 0 at each landmark's own cell, inf exactly on the cells
    its landmark cannot reach, and a float32 column's scale no closer to 1 than
    :func:`table_scale` of its costs (a scaled or edited table would break MLB A*'s
    exactness)."""
    t = lm.table
    if checksum is not None and checksum != _checksum(
            lm.cells, t, lm.scale if version >= 3 else None):
        raise LandmarkError(f"{path}: the table does not match its checksum (edited or "
                            "corrupt); rebuild it with Landmarks.build")
    if np.isnan(t).any() or (t < 0).any():
        raise LandmarkError(f"{path}: the table holds NaN or negative costs")
    if t.dtype == np.float32:
        for k in range(lm.count):
            col = t[:, k].astype(np.float64) / lm.scale[k]
            if lm.scale[k] > table_scale(col):
                raise LandmarkError(f"{path}: landmark {k}'s float32 column is stored at "
                                    f"scale {lm.scale[k]!r}, too close to 1 for its "
                                    "rounding; rebuild the tables with Landmarks.build")
    h, w = lm.shape
    graph = _graph.graph_for(costmap, model)
    for k, (r, c) in enumerate(lm.cells.tolist()):
        if not (0 <= r < h and 0 <= c < w):
            raise LandmarkError(f"{path}: landmark cell ({r}, {c}) is outside the grid")
        own = r * w + c
        if t[own, k] != 0.0:
            raise LandmarkError(f"{path}: landmark {k}'s cost to its own cell ({r}, {c}) is "
                                f"{t[own, k]!r}, not 0")
        if graph.labels is not None and graph.labels[own] != 0:
            unreachable = graph.labels != graph.labels[own]
            if not np.array_equal(np.isinf(t[:, k]), unreachable):
                raise LandmarkError(f"{path}: landmark {k}'s table is infinite on other "
                                    "cells than the ones it cannot reach")
    _check_entries(path, lm, costmap, model)


def _check_entries(path: object, lm: Landmarks, costmap: Costmap, model: CostModel,
                   per_landmark: int = 1) -> None:
    """Recompute a few entries (an A* query from the landmark to a random reachable cell,
    seeded) and compare: a table scaled or edited consistently still fails here."""
    from .planning import astar

    rng = np.random.default_rng(len(lm.table))
    w = lm.shape[1]
    for k, (r, c) in enumerate(lm.cells.tolist()):
        reach = np.flatnonzero(np.isfinite(lm.table[:, k]))
        if reach.size < 2:
            continue
        for flat in rng.choice(reach, size=min(per_landmark, reach.size), replace=False):
            goal = divmod(int(flat), w)
            if goal == (r, c):
                continue
            want = astar(costmap, (r, c), goal, cost_model=model).cost
            got = float(lm.table[flat, k])
            want_stored = lm.scale[k] * want  # rounded down to float32 in such a table
            slack = float(np.spacing(np.float32(want_stored))) if lm.table.dtype == np.float32 \
                else 0.0
            if not abs(got - want_stored) <= 1e-9 * max(1.0, want) + slack:
                raise LandmarkError(
                    f"{path}: landmark {k}'s table says {got!r} to cell {goal}, a search "
                    f"finds {want!r}; rebuild the tables with Landmarks.build")
