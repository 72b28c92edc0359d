"""``mlb-nav bench``: the thesis's Table 2 reproduced honestly.

Every planner runs on the same costmap and cost model (the thesis's: inflation radius 5
cells at 0.05 m/cell, alpha = 1/25, beta = 5): MLB A* (exact), bidirectional A*, A*,
Dijkstra, MLB A* as the thesis published it (``variant="thesis"``, not optimal) and
scipy's Dijkstra on the CSR graph of :func:`planners.to_csgraph` as an outside reference
for the optimum. Times are medians over repeats with the JIT warm; the landmark
preprocessing is timed separately, once per map.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

__all__ = ["PARTIAL", "THESIS_SECONDS", "BenchQuery", "BenchRow", "bench", "bench_planners",
           "bench_queries", "markdown_report", "save_overlays"]

def bench_planners() -> tuple[str, ...]:
    """Rows of the table, in order: the keys of :func:`planners.measure.planner_rows`, then
    "scipy", the outside reference."""
    from planners.measure import planner_rows

    return (*(r.key for r in planner_rows()), "scipy")


def __getattr__(name: str) -> Any:
    # BENCH_PLANNERS (the rows of the table, see bench_planners) is computed on first use:
    # this module imports only the standard library, so that `mlb-nav --help` stays fast.
    if name == "BENCH_PLANNERS":
        return bench_planners()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
#: The thesis's published path-finding times [s] (pure Python, dict and heapq), per
#: ``(layout, query)``. Environments 2 and 3 report one trip each; we take our ``long``
#: queries of ``open`` and ``corridors`` for them (the thesis gives no coordinates).
THESIS_SECONDS: dict[tuple[str, str], dict[str, float]] = {
    ("thesis", "long"): {"mlb_astar": 1.187, "astar": 2.217, "dijkstra": 1.571,
                         "bidirectional_astar": 1.637},
    ("thesis", "medium"): {"mlb_astar": 0.249, "astar": 1.574, "dijkstra": 1.607,
                           "bidirectional_astar": 1.085},
    ("thesis", "short"): {"mlb_astar": 0.143, "astar": 1.097, "dijkstra": 1.317,
                          "bidirectional_astar": 1.061},
    ("open", "long"): {"mlb_astar": 0.070, "astar": 0.217, "dijkstra": 0.107,
                       "bidirectional_astar": 0.211},
    ("corridors", "long"): {"mlb_astar": 0.165, "astar": 0.431, "dijkstra": 0.185,
                            "bidirectional_astar": 0.470},
}
#: Where ``mlb-nav bench`` writes each query's rows as it finishes (``--resume`` reads it).
PARTIAL = "bench.partial.jsonl"
_TEST_NAMES = {("thesis", "long"): "Test 1", ("thesis", "medium"): "Test 2",
               ("thesis", "short"): "Test 3", ("open", "long"): "Env 2",
               ("corridors", "long"): "Env 3"}


@dataclass(frozen=True)
class BenchQuery:
    """One start-goal query on one map.

    Attributes
    ----------
    map : str
        Map name (a layout name or the YAML's stem).
    name : str
        Query name (``long``, ``medium``, ``short`` or ``custom``).
    costmap : planners.Costmap
    start, goal : tuple of int
        Cells ``(row, col)``.
    """

    map: str
    name: str
    costmap: Any
    start: tuple[int, int]
    goal: tuple[int, int]

    @property
    def label(self) -> str:
        test = _TEST_NAMES.get((self.map, self.name))
        return f"{self.map} {self.name}" + (f" ({test})" if test else "")

    @property
    def thesis_seconds(self) -> dict[str, float]:
        return THESIS_SECONDS.get((self.map, self.name), {})


@dataclass(frozen=True)
class BenchRow:
    """One planner on one query. ``seconds`` is the median query time [s]; ``gap`` the
    relative cost gap to scipy's optimum; ``speedup`` the thesis's time over ours (nan
    where the thesis has no figure). ``result`` is the planner's last PlanResult (None
    for scipy)."""

    query: BenchQuery
    planner: str
    seconds: float
    expansions: int
    cost: float
    length: float
    max_cost: int
    gap: float
    speedup: float
    result: Any = None


@dataclass(frozen=True)
class BenchReport:
    """All rows, and the landmark preprocessing time per map [s]."""

    rows: tuple[BenchRow, ...]
    landmark_seconds: dict[str, float]
    repeats: int

    def rows_of(self, query: BenchQuery) -> list[BenchRow]:
        return [r for r in self.rows if r.query is query]

    @property
    def queries(self) -> list[BenchQuery]:
        seen: list[BenchQuery] = []
        for r in self.rows:
            if not any(q is r.query for q in seen):
                seen.append(r.query)
        return seen


def bench_queries(layouts: Sequence[str] = ("thesis", "open", "corridors"), *,
                  resolution: float = 0.05, inflation_cells: int = 5,
                  map_path: str | None = None, start: Sequence[float] | None = None,
                  goal: Sequence[float] | None = None) -> list[BenchQuery]:
    """The named queries of ``layouts`` and, with ``map_path``, the query ``start`` ->
    ``goal`` [m] on that ROS map_server YAML (its own resolution)."""
    import warehouses

    out = []
    for name in layouts:
        layout = warehouses.generate(name)
        cm = layout.to_costmap(resolution=resolution, inflation_cells=inflation_cells)
        for qname, (s, g) in layout.queries.items():
            out.append(BenchQuery(name, qname, cm, _cell(cm, s), _cell(cm, g)))
    if map_path is not None:
        if start is None or goal is None:
            raise ValueError("--map needs --start X Y and --goal X Y [m]")
        cm = warehouses.load_map(map_path).to_costmap(inflation_cells=inflation_cells)
        s_cell, g_cell = _cell(cm, start, "start"), _cell(cm, goal, "goal")
        labels, _ = warehouses.free_regions(cm)  # checked now, before any timing runs
        for what, xy, rc in (("start", start, s_cell), ("goal", goal, g_cell)):
            if labels[rc] == 0:
                raise ValueError(f"the {what} {tuple(xy)} m is on an obstacle or too close to "
                                 f"one (cost {int(cm.costs[rc])} at cell {rc})")
        if labels[s_cell] != labels[g_cell]:
            raise ValueError(f"the goal {tuple(goal)} m cannot be reached from the start "
                             f"{tuple(start)} m (different connected regions)")
        out.append(BenchQuery(Path(map_path).stem, "custom", cm, s_cell, g_cell))
    elif start is not None or goal is not None:
        raise ValueError("--start and --goal need --map")
    return out


def _cell(cm: Any, xy: Sequence[float], what: str = "point") -> tuple[int, int]:
    if len(xy) != 2 or not all(math.isfinite(float(v)) for v in xy):
        raise ValueError(f"the {what} must be a finite (x, y) [m], got {xy!r}")
    rc = cm.world_to_cell(tuple(float(v) for v in xy))
    r, c = int(rc[0]), int(rc[1])
    if not cm.in_bounds((r, c)):
        raise ValueError(f"the {what} {tuple(xy)} m lies outside the map")
    return r, c


def bench(queries: Sequence[BenchQuery], *, repeats: int = 5, progress: bool = False,
          backend: str = "local", address: str | None = None,
          partial: str | Path | None = None, resume: bool = False) -> BenchReport:
    """Time every row of :func:`bench_planners` on every query.

    ``backend="ray"`` times the maps as Ray tasks (one per map, at ``address`` or on a
    local Ray): the paths, costs and expansions are the same as here; the times are those
    of the node each map ran on (on one shared machine, maps timed side by side slow each
    other down: use it on a cluster).

    With ``partial``, each query's rows (paths included) are appended to that JSON-lines
    file as the query finishes; with ``resume`` too, the queries already in it (the same
    map costs, cells and ``repeats``) are taken from it and not run again.

    Examples
    --------
    >>> rep = bench(bench_queries(["open"]), repeats=1)  # doctest: +SKIP
    >>> {r.planner: round(r.gap, 9) for r in rep.rows if r.query.name == "long"}
    ... # doctest: +SKIP
    """
    from tqdm import tqdm

    import planners

    if repeats < 1:
        raise ValueError(f"repeats must be >= 1, got {repeats}")
    from ._partial import open_partial, read_partial

    model = planners.CostModel.thesis()
    landmark_seconds: dict[str, float] = {}
    keys = _query_keys(queries)
    header = {"repeats": repeats, "cost_model": "thesis"}
    done: dict[str, dict[str, Any]] = {}
    if partial is not None and resume:
        done = {_key_text(rec["query"]): rec
                for rec in read_partial(partial, header, "another --repeats")}
    kept = [done[k] for k in keys if k in done]
    todo = [q for q, k in zip(queries, keys, strict=True) if k not in done]
    per_query = len(bench_planners())
    bar = tqdm(total=len(queries) * per_query, initial=len(kept) * per_query, desc="bench",
               unit="run", disable=not progress, leave=False)
    log = open_partial(partial, header, kept) if partial is not None else None

    def arrived(rows: list[BenchRow], seconds: dict[str, float]) -> None:
        if log is not None:
            _log_rows(log, rows, seconds)

    try:
        if backend == "local":
            rows = _bench_rows(todo, repeats, model, bar, landmark_seconds, arrived)
        else:
            rows = _bench_remote(todo, repeats, bar, landmark_seconds, backend, address,
                                 arrived)
    finally:
        bar.close()
        if log is not None:
            log.close()
    if kept:
        by_key = dict(zip(keys, queries, strict=True))
        for rec in kept:
            q = by_key[_key_text(rec["query"])]
            rows += [_row_from_json(q, d) for d in rec["rows"]]
            if rec["landmark_seconds"] is not None:
                landmark_seconds.setdefault(q.map, rec["landmark_seconds"])
        order = {(q.map, q.name): i for i, q in enumerate(queries)}
        rows.sort(key=lambda r: order[(r.query.map, r.query.name)])  # planner order kept
        landmark_seconds = {q.map: landmark_seconds[q.map] for q in queries
                            if q.map in landmark_seconds}
    return BenchReport(tuple(rows), landmark_seconds, repeats)


def _query_keys(queries: Sequence[BenchQuery]) -> list[str]:
    """What makes a query's rows reusable: its names, cells and costmap (a digest of the
    costs, the shape and the resolution), as JSON text."""
    import hashlib

    import numpy as np

    digests: dict[int, str] = {}
    out = []
    for q in queries:
        cm = q.costmap
        if id(cm) not in digests:
            h = hashlib.sha1(np.ascontiguousarray(cm.costs).tobytes())
            h.update(repr((cm.costs.shape, float(cm.resolution))).encode())
            digests[id(cm)] = h.hexdigest()
        out.append(_key_text([q.map, q.name, list(q.start), list(q.goal), digests[id(cm)]]))
    return out


def _key_text(key: Any) -> str:
    import json

    return json.dumps(key)


_RESULT_FIELDS = ("planner", "cost", "length", "max_cost", "expansions", "seconds",
                  "smoothing_seconds", "preprocessing_seconds", "resolution")


def _log_rows(log: Any, rows: list[BenchRow], seconds: dict[str, float]) -> None:
    """One partial-file line per query of ``rows`` (its rows, in order, paths included)."""
    import json

    from ._partial import write_lines

    groups: dict[int, list[BenchRow]] = {}
    for r in rows:
        groups.setdefault(id(r.query), []).append(r)
    records = []
    for rs in groups.values():
        q = rs[0].query
        records.append({"query": json.loads(_query_keys([q])[0]),
                        "landmark_seconds": seconds.get(q.map),
                        "rows": [_row_json(r) for r in rs]})
    write_lines(log, records)


def _row_json(r: BenchRow) -> dict[str, Any]:
    res = r.result
    return {"planner": r.planner, "seconds": r.seconds, "expansions": r.expansions,
            "cost": r.cost, "length": r.length, "max_cost": r.max_cost, "gap": r.gap,
            "speedup": r.speedup,
            "result": None if res is None else {
                **{k: getattr(res, k) for k in _RESULT_FIELDS},
                "path": res.path.tolist(), "waypoints": res.waypoints.tolist(),
                "origin": list(res.origin)}}


def _row_from_json(q: BenchQuery, d: dict[str, Any]) -> BenchRow:
    from planners import PlanResult

    res = d["result"]
    if res is not None:
        res = PlanResult(**{**res, "origin": tuple(res["origin"])})
    return BenchRow(q, d["planner"], d["seconds"], d["expansions"], d["cost"], d["length"],
                    d["max_cost"], d["gap"], d["speedup"], res)


def _bench_map(task: tuple[list[BenchQuery], int]) -> tuple[list[BenchRow], dict[str, float]]:
    """The rows and landmark time of one map's queries (a task of a remote backend)."""
    import planners

    seconds: dict[str, float] = {}
    rows = _bench_rows(task[0], task[1], planners.CostModel.thesis(), None, seconds)
    return rows, seconds


def _bench_remote(queries: Sequence[BenchQuery], repeats: int, bar: Any,
                  landmark_seconds: dict[str, float], backend: str, address: str | None,
                  arrived: Any = None) -> list[BenchRow]:
    from ._backends import run_tasks

    groups: dict[int, list[BenchQuery]] = {}
    for q in queries:
        groups.setdefault(id(q.costmap), []).append(q)
    order = {(q.map, q.name): i for i, q in enumerate(queries)}
    rows: list[BenchRow] = []
    for part, seconds in run_tasks(_bench_map, [(g, repeats) for g in groups.values()],
                                   backend=backend, workers=len(groups), address=address):
        rows += part
        landmark_seconds.update(seconds)
        bar.update(len(part))
        if arrived is not None:
            arrived(part, seconds)
    rows.sort(key=lambda r: order[(r.query.map, r.query.name)])  # stable: planner order kept
    return rows


def _bench_rows(queries: Sequence[BenchQuery], repeats: int, model: Any, bar: Any,
                landmark_seconds: dict[str, float], arrived: Any = None) -> list[BenchRow]:
    import numpy as np

    import planners
    from planners.measure import planner_rows, scipy_field, time_row

    rows: list[BenchRow] = []
    bench_rows = planner_rows()
    tables: dict[int, tuple[Any, Any]] = {}
    for q in queries:
        key = id(q.costmap)
        if key not in tables:
            planners.Landmarks.build(q.costmap, model)  # compiles the kernels once
            lm = planners.Landmarks.build(q.costmap, model)
            landmark_seconds[q.map] = lm.seconds
            tables[key] = (lm, planners.to_csgraph(q.costmap, model))
            for row in bench_rows:  # warm every kernel on this map
                row.run(q.costmap, q.start, q.goal, cost_model=model, landmarks=lm)
        lm, csr = tables[key]
        w = q.costmap.shape[1]
        scipy_seconds, d = scipy_field(csr, q.start, w, repeats)
        optimum = float(d[q.goal[0] * w + q.goal[1]])
        if not math.isfinite(optimum):
            raise ValueError(f"{q.label}: the goal is unreachable from the start")
        thesis = q.thesis_seconds
        per_query = []
        for row in bench_rows:
            timed = time_row(row, q.costmap, [(q.start, q.goal)], repeats, cost_model=model,
                             landmarks=lm)
            p, t, r = row.key, float(timed.seconds[0]), timed.results[0]
            per_query.append(BenchRow(q, p, t, r.expansions, r.cost, r.length, r.max_cost,
                                      abs(r.cost - optimum) / optimum,
                                      thesis[p] / t if p in thesis else math.nan, r))
            if bar is not None:
                bar.update(1)
        per_query.append(BenchRow(q, "scipy", scipy_seconds, int(np.isfinite(d).sum()),
                                  optimum, math.nan, -1, 0.0, math.nan))
        rows += per_query
        if bar is not None:
            bar.update(1)
        if arrived is not None:  # the query's rows, as they are done
            arrived(per_query, landmark_seconds)
    return rows


def recommended(rows: Sequence[BenchRow]) -> str:
    """The thesis's GUI rule: the planner with the lowest 0.5 x normalised time + 0.5 x
    normalised length (each divided by its maximum over the planners compared)."""
    cands = [r for r in rows if r.result is not None]
    tmax = max(r.seconds for r in cands)
    lmax = max(r.length for r in cands)
    score = {r.planner: 0.5 * r.seconds / tmax + 0.5 * r.length / lmax for r in cands}
    return min(score, key=score.__getitem__)


def ranking(rows: Sequence[BenchRow]) -> list[str]:
    """A plain ranking: the optimal planners (gap <= 1e-9) by time, then the others by
    cost."""
    cands = [r for r in rows if r.result is not None]
    exact = sorted((r for r in cands if r.gap <= 1e-9), key=lambda r: r.seconds)
    rest = sorted((r for r in cands if r.gap > 1e-9), key=lambda r: (r.cost, r.seconds))
    return [r.planner for r in exact + rest]


def _ms(x: float) -> str:
    return f"{x * 1e3:.3f}" if x < 0.1 else f"{x * 1e3:.1f}"


def markdown_report(report: BenchReport) -> str:
    """The table (one row per query and planner), the recommendation and ranking per
    query, and the landmark preprocessing times."""
    from ._common import markdown

    header = ["query", "planner", "median ms", "expanded", "cost", "length m",
              "max cost", "gap to optimum", "thesis s", "speed-up vs thesis"]
    rows = []
    for r in report.rows:
        thesis = r.query.thesis_seconds.get(r.planner)
        rows.append([
            r.query.label, r.planner, _ms(r.seconds), f"{r.expansions:,}", f"{r.cost:.3f}",
            "" if math.isnan(r.length) else f"{r.length:.2f}",
            "" if r.max_cost < 0 else str(r.max_cost), f"{r.gap:.1e}",
            "" if thesis is None else f"{thesis:.3f}",
            "" if math.isnan(r.speedup) else f"{r.speedup:,.0f}x",
        ])
    out = [markdown(header, rows), ""]
    rec_rows = []
    for q in report.queries:
        rs = report.rows_of(q)
        rec_rows.append([q.label, recommended(rs), " > ".join(ranking(rs))])
    out += [markdown(["query", "recommended (0.5 time + 0.5 length)",
                      "plain ranking (optimal by time, then by cost)"], rec_rows), ""]
    out.append("Landmark preprocessing (16 landmarks, once per map, not in the times): "
               + ", ".join(f"{m} {s:.3f} s" for m, s in report.landmark_seconds.items())
               + f". Median of {report.repeats} repeats, JIT warm; scipy = single-source "
               "Dijkstra on the CSR graph (whole table), expanded = cells it reached.")
    return "\n".join(out)


def overlay(query: BenchQuery, rows: Sequence[BenchRow], scale: int = 1) -> Any:
    """The costmap (inflated band shown) with every planner's path in the thesis's colours,
    start (green) and goal (red) marked, and a legend."""
    import numpy as np
    from PIL import Image, ImageDraw

    from planners import DEFAULT_PLANNER
    from planners.measure import THESIS_VARIANT
    from planners.pictures import PLANNER_COLOURS, plan_picture

    results = [r.result for r in rows if r.result is not None]
    # Draw the thesis variant first so the exact planners' paths lie on top.
    results.sort(key=lambda r: r.planner != THESIS_VARIANT.key)
    results.sort(key=lambda r: r.planner == DEFAULT_PLANNER)
    img = plan_picture(query.costmap, results, scale=scale, width=2)
    legend_h = 18 * (len(results) + 1) + 8
    pic = Image.new("RGB", (img.shape[1], img.shape[0] + legend_h), (255, 255, 255))
    pic.paste(Image.fromarray(img), (0, 0))
    draw = ImageDraw.Draw(pic)
    y = img.shape[0] + 6
    draw.text((8, y), f"{query.label}: start green, goal red", fill=(0, 0, 0))
    by_name = {r.planner: r for r in rows}
    order = bench_planners()
    for res in sorted(results, key=lambda r: order.index(r.planner)):
        y += 18
        row = by_name[res.planner]
        colour = PLANNER_COLOURS.get(res.planner, (0, 0, 0))
        draw.rectangle([8, y + 3, 26, y + 11], fill=colour)
        draw.text((32, y), f"{res.planner}: {row.length:.2f} m, cost {row.cost:.2f}, "
                  f"{_ms(row.seconds)} ms", fill=(0, 0, 0))
    return np.asarray(pic)


def save_overlays(report: BenchReport, out: str | Path, scale: int = 1) -> list[Path]:
    """One PNG per query, ``<out>/bench_<map>_<query>.png``."""
    from planners.pictures import save_png

    from ._common import out_dir

    folder = out_dir(out)
    return [save_png(overlay(q, report.rows_of(q), scale), folder / f"bench_{q.map}_{q.name}.png")
            for q in report.queries]


# -- mlb-nav bench -------------------------------------------------------------------------


def _add_bench(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "bench", help="the thesis's planner comparison (Table 2) reproduced honestly",
        description=("Time MLB A*, bidirectional A*, A*, Dijkstra, MLB A* as the thesis "
                     "published it and scipy's Dijkstra on the named queries of the layouts "
                     "(thesis = Tests 1-3) and on --map with --start/--goal. Prints a "
                     "markdown table; writes it and one PNG overlay per query under --out."))
    p.add_argument("--layouts", nargs="*", default=["thesis", "open", "corridors"],
                   help="layouts whose named queries run (default: thesis open corridors)")
    p.add_argument("--map", default=None, help="a ROS map_server YAML")
    p.add_argument("--start", type=float, nargs=2, metavar=("X", "Y"), help="[m], with --map")
    p.add_argument("--goal", type=float, nargs=2, metavar=("X", "Y"), help="[m], with --map")
    from ._common import float_arg, int_arg

    p.add_argument("--repeats", type=int_arg(1, 1000), default=7,
                   help="repeats per query (default 7)")
    p.add_argument("--resolution", type=float_arg(0, strict=True), default=0.05,
                   help="[m/cell] of the layouts")
    p.add_argument("--inflation-radius", type=int_arg(0, 1000), default=5,
                   help="[cells] (default 5)")
    from ._backends import add_backend_args

    add_backend_args(p)
    p.add_argument("--resume", action="store_true",
                   help=f"take the queries already in <out>/{PARTIAL} (written as each "
                        "query finishes; an interrupted run leaves it) instead of timing "
                        "them again")
    p.add_argument("--out", default="out")
    p.set_defaults(func=_cmd_bench)


def _cmd_bench(args: argparse.Namespace) -> int:
    from ._common import prepare_out

    prepare_out(args.out)  # before the timing runs
    queries = bench_queries(args.layouts, resolution=args.resolution,
                            inflation_cells=args.inflation_radius, map_path=args.map,
                            start=args.start, goal=args.goal)
    if not queries:
        raise ValueError("nothing to run: give --layouts or --map")
    partial = Path(args.out) / PARTIAL
    report = bench(queries, repeats=args.repeats, progress=True, backend=args.backend,
                   address=args.address, partial=partial, resume=args.resume)
    text = markdown_report(report)
    print(text)
    from ._common import out_dir

    out = out_dir(args.out)
    (out / "bench.md").write_text(text + "\n")
    print(f"\nwrote {out / 'bench.md'}")
    for path in save_overlays(report, out):
        print(f"wrote {path}")
    partial.unlink(missing_ok=True)  # all in bench.md now
    return 0
