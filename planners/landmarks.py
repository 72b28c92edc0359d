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
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import ndimage

from . import _graph
from ._kernels.coverage import greedy_cover
from ._threads import on_threads
from .cost_model import CostModel
from .costmap import LETHAL, Costmap
from .errors import CostmapError, LandmarkError
from .files import write_atomic

__all__ = ["STRATEGIES", "Landmarks", "distance_fields"]

STRATEGIES = ("sectors", "farthest", "thesis", "coverage")
#: The ``"coverage"`` selection: seeded random pairs it covers, and the size [cells] of the
#: coarse copy of the graph it measures them on.
COVER_PAIRS = 50
COVER_CELLS = 10_000
_FORMAT_VERSION = 2  # 2: with a checksum of the cells and table; 1 still loads
_READABLE_VERSIONS = (1, 2)


class TableBudgetError(LandmarkError):
    """The landmark tables would need more memory than :attr:`Landmarks.budget_bytes`."""


def _checksum(cells: NDArray[np.int64], table: NDArray[np.float64]) -> str:
    """BLAKE2b of the landmark cells and the table's values (as saved)."""
    h = hashlib.blake2b(digest_size=16)
    h.update(np.ascontiguousarray(cells, dtype="<i8").tobytes())
    h.update(np.ascontiguousarray(table, dtype="<f8").data)
    return h.hexdigest()


def distance_fields(
    graph: _graph.GridGraph,
    sources: list[int],
    threads: int | None = None,
    out: NDArray[np.float64] | None = None,
    columns: list[int] | None = None,
) -> NDArray[np.float64]:
    """Single-source cost fields on threads, one per source: rows of a new
    (len(sources), N) array, or, with ``out`` a cell-major (N, L) table, its ``columns``
    (default 0, 1, ...), written in place, so no second copy of the table is held."""
    if out is None:
        out = np.empty((len(sources), graph.n))
        views = list(out)
    else:
        cols = list(range(len(sources))) if columns is None else columns
        views = [out[:, k] for k in cols]
    if not sources:
        return out
    if threads is None:
        threads = os.cpu_count() or 1

    def work(jobs: Iterator[int], _thread: int) -> None:
        # One queue and one contiguous field per thread, reused field by field: the search
        # runs on a compact array (a table column is strided), then the field is copied in.
        buffers = _graph.FieldBuffers(graph)
        scratch = np.empty(graph.n)
        for k in jobs:
            _graph.cost_field(graph, np.array([sources[k]], dtype=np.int64), scratch, buffers)
            views[k][:] = scratch

    on_threads(len(sources), max(1, min(int(threads), len(sources))), work)
    return out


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
    table: NDArray[np.float64], costs: NDArray[np.uint8],
) -> tuple[list[int], int]:
    """Landmark cells (flat), and how many of them (the first ``done``) selection has
    already written their fields for, into those columns of ``table`` (N, >= count)."""
    h, w = graph.shape
    if strategy == "thesis":
        return _snap(graph, [(0, 0), (0, w - 1), (h - 1, 0), (h - 1, w - 1), (h // 2, w // 2)]), 0
    centre = _snap(graph, [(h // 2, w // 2)])[0]
    f0 = _graph.cost_field(graph, np.array([centre], dtype=np.int64))
    reach = np.flatnonzero(np.isfinite(f0))
    chosen: list[int] = []
    done = 0
    if strategy in ("sectors", "coverage"):
        # "coverage": two thirds by sectors, the rest by cover
        sectors = count if strategy == "sectors" else max(1, (2 * count) // 3)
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
        mind = f0
        if chosen:
            done = len(chosen)
            distance_fields(graph, chosen, threads, out=table, columns=list(range(done)))
            mind = np.full(graph.n, np.inf)
            for k in range(done):
                np.minimum(mind, table[:, k], out=mind)
        buffers = _graph.FieldBuffers(graph)
        scratch = np.empty(graph.n)
        while len(chosen) < min(count, len(reach)):
            m = np.where(np.isfinite(mind), mind, -1.0)
            cand = int(np.argmax(m))
            if m[cand] <= 0.0:
                break
            chosen.append(cand)
            field = _graph.cost_field(graph, np.array([cand], dtype=np.int64), scratch, buffers)
            table[:, done] = field
            done += 1
            np.minimum(mind, field, out=mind)  # f0 itself is not read again once chosen
    if not chosen:  # nothing is farther than the centre (a one-cell region)
        chosen.append(centre)
        table[:, 0] = f0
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
    table : ndarray of float64, shape (H * W, L)
        ``table[r * W + c, k]`` is the cost between landmark k and cell (r, c); inf where
        unreachable. Read-only.
    strategy : str
        How the cells were chosen.
    seconds : float
        Build time [s] (selection and tables).
    """

    def __init__(
        self,
        cells: NDArray[np.int64],
        table: NDArray[np.float64],
        *,
        shape: tuple[int, int],
        model: CostModel,
        fingerprint: str,
        strategy: str,
        seconds: float = 0.0,
    ) -> None:
        self.cells = np.asarray(cells, dtype=np.int64).reshape(-1, 2)
        self.table = np.ascontiguousarray(table, dtype=np.float64)
        self.table.flags.writeable = False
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
        """Memory of the table [bytes]: 8 x cells x landmarks."""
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
    ) -> Landmarks:
        """Select landmarks and compute their tables.

        Parameters
        ----------
        costmap : Costmap
        cost_model : CostModel, optional
            Default ``CostModel.thesis()``.
        count : int
            Number of landmarks for ``"sectors"``, ``"farthest"`` and ``"coverage"``
            (default 16).
        strategy : {"sectors", "farthest", "thesis", "coverage"}
            ``"sectors"``: the cell farthest (by path cost) from the centre in each of
            ``count`` angle sectors around it. ``"farthest"``: farthest-point selection by
            path cost. ``"coverage"``: two thirds of ``count`` by sectors, then, greedily,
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
            The need is estimated before anything is built: the table, 8 bytes per cell
            and landmark (written in place, column by column), and the working arrays,
            8 bytes per cell times 2 + 6 per thread (the centre's and the nearest
            landmark's fields; each thread's field and its share of the bucket queue).
            Past the budget a :class:`TableBudgetError` names the size and the options.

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
        _check_budget(costmap, count, cells, cls.budget_bytes if budget_bytes is None
                      else budget_bytes, threads)
        t0 = time.perf_counter()
        graph = _graph.graph_for(costmap, model)
        if graph.n_components == 0:
            raise LandmarkError("the costmap has no passable cell to place a landmark on")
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
            table = np.empty((graph.n, len(flat)))
        else:
            if strategy not in STRATEGIES:
                raise LandmarkError(
                    f"unknown landmark strategy {strategy!r}; choose one of {STRATEGIES}"
                )
            if isinstance(count, bool) or not isinstance(count, (int, np.integer)) or count < 1:
                raise LandmarkError(f"count must be an int >= 1, got {count!r}")
            # one cell-major table, written column by column: no second copy is held
            table = np.empty((graph.n, 5 if strategy == "thesis" else int(count)))
            flat, done = _select(graph, int(count), strategy, threads, table, costmap.costs)
            if len(flat) < table.shape[1]:  # fewer distinct landmarks than asked for
                table = np.ascontiguousarray(table[:, : len(flat)])
        distance_fields(graph, flat[done:], threads, out=table,
                        columns=list(range(done, len(flat))))
        rc_out = np.array([divmod(f, graph.width) for f in flat], dtype=np.int64)
        return cls(
            rc_out,
            table,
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
                shape=np.array(self.shape),
                fingerprint=np.array(self.fingerprint),
                strategy=np.array(self.strategy),
                model=np.array(
                    [m.alpha, m.beta, m.corner_cutting, m.allow_unknown, m.unknown_cost],
                    dtype=np.float64,
                ),
                checksum=np.array(_checksum(self.cells, self.table)),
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
        _check_values(path, lm, costmap, model, checksum)
        return lm


#: Working arrays of a build, in units of 8 bytes per cell: 2, plus this many per thread.
_WORK_PER_THREAD = 6


def _check_budget(costmap: Costmap, count: object, cells: ArrayLike | None,
                  budget: int, threads: int | None) -> None:
    """Refuse, before building, tables that need more than ``budget`` bytes."""
    if isinstance(budget, bool) or not isinstance(budget, (int, np.integer)) or budget < 1:
        raise LandmarkError(f"budget_bytes must be an int >= 1, got {budget!r}")
    n_lm = (np.asarray(cells).reshape(-1, 2).shape[0] if cells is not None
            else int(count) if isinstance(count, (int, np.integer)) else 0)
    n_lm = max(n_lm, 1)
    workers = max(1, min(int(threads) if threads else os.cpu_count() or 1, n_lm))
    unit = 8 * int(costmap.costs.size)  # one float64 per cell
    work = 2 + _WORK_PER_THREAD * workers
    need = unit * (n_lm + work)
    if need > budget:
        h, w = costmap.shape
        fit = max(0, budget // unit - work)
        raise TableBudgetError(
            f"landmark tables for {n_lm} landmarks on a {h} x {w} grid need about "
            f"{need / 2**30:.2f} GiB ({unit * n_lm / 2**30:.2f} GiB of tables and "
            f"{unit * work / 2**30:.2f} GiB of working arrays on {workers} thread(s)), above "
            f"the budget of {budget / 2**30:.2f} GiB; use fewer landmarks "
            f"(Landmarks.build(count=...); {fit} fit), the 'astar' planner (no tables), or "
            f"raise planners.Landmarks.budget_bytes"
        )


def _check_values(path: object, lm: Landmarks, costmap: Costmap, model: CostModel,
                  checksum: str | None) -> None:
    """A loaded table must be what :meth:`Landmarks.build` writes: the saved checksum,
    no NaN, no negative value, 0 at each landmark's own cell, and inf exactly on the cells
    its landmark cannot reach (a scaled or edited table would break MLB A*'s exactness)."""
    t = lm.table
    if checksum is not None and checksum != _checksum(lm.cells, t):
        raise LandmarkError(f"{path}: the table does not match its checksum (edited or "
                            "corrupt); rebuild it with Landmarks.build")
    if np.isnan(t).any() or (t < 0).any():
        raise LandmarkError(f"{path}: the table holds NaN or negative costs")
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
            if not abs(got - want) <= 1e-9 * max(1.0, want):
                raise LandmarkError(
                    f"{path}: landmark {k}'s table says {got!r} to cell {goal}, a search "
                    f"finds {want!r}; rebuild the tables with Landmarks.build")
