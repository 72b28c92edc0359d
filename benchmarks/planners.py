"""Planner benchmark: query times, expansions and costs of the four planners against scipy.

Run ``python -m benchmarks.planners`` (full) or ``--quick`` (what ``make demo`` runs).

Maps: the thesis warehouse (600 x 1000 cells at 0.05 m, thesis cost model) and the four
Moving AI warehouse maps (uniform cost model, no corner cutting). Queries: 20 seeded random
pairs at least 30 m (600 cells) apart on the 600 x 1000 map (a third of the diagonal on the
smaller maps), plus named corner-to-corner and aisle-to-aisle pairs. Every time is a median
over repeats with the JIT warm; scipy's single-source Dijkstra on a prebuilt CSR graph is
timed in the same run as the baseline.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.sparse.csgraph import dijkstra as scipy_dijkstra
from tqdm import tqdm

import planners
from benchmarks._report import check, markdown
from planners import Costmap, CostModel, Landmarks, ThesisInflation
from planners.measure import planner_rows, scipy_field, time_row
from warehouses import read_movingai_map

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT.parent / "shared" / "data" / "movingai"
MOVINGAI_MAPS = (
    "warehouse-10-20-10-2-1",
    "warehouse-10-20-10-2-2",
    "warehouse-20-40-10-2-1",
    "warehouse-20-40-10-2-2",
)
#: The rows: every planner of the registry that plans once, then the thesis's variant.
ROWS = {r.key: r for r in planner_rows()}
PLANNER_ROWS = tuple(ROWS)


@dataclass
class BenchMap:
    name: str
    costmap: Costmap
    model: CostModel
    random_pairs: list[tuple[tuple[int, int], tuple[int, int]]]
    named_pairs: dict[str, tuple[tuple[int, int], tuple[int, int]]] = field(default_factory=dict)


def warehouse_costmap() -> tuple[
    str, Costmap, dict[str, tuple[tuple[float, float], tuple[float, float]]]
]:
    """The 600 x 1000 warehouse: the thesis layout when the warehouses package has it."""
    try:
        import warehouses

        layout = warehouses.generate("thesis")
        cm = layout.to_costmap(resolution=0.05, inflation_cells=5)
        return "thesis warehouse 600x1000", cm, dict(layout.queries)
    except (ImportError, AttributeError):
        return "shelf-row stand-in 600x1000", Costmap.from_occupancy(standin_occupancy()), {}


def standin_occupancy() -> np.ndarray:
    """600 x 1000 cells: an outer wall, two blocks of 2.14 m x 17.74 m shelf rows, 2 m aisles."""
    occ = np.zeros((600, 1000), bool)
    occ[0, :] = occ[-1, :] = occ[:, 0] = occ[:, -1] = True
    for x0 in (60, 560):
        for r in range(60, 560, 83):
            occ[r : r + 43, x0 : x0 + 355] = True
    return occ


def nearest_passable(cm: Costmap, rc: tuple[int, int], main: np.ndarray) -> tuple[int, int]:
    cells = np.argwhere(main & (cm.costs == 0))
    if len(cells) == 0:
        cells = np.argwhere(main)
    k = int(np.argmin(np.hypot(cells[:, 0] - rc[0], cells[:, 1] - rc[1])))
    return int(cells[k, 0]), int(cells[k, 1])


def main_region(cm: Costmap, model: CostModel) -> np.ndarray:
    from scipy import ndimage

    lab, _n = ndimage.label(model.passable(cm))
    counts = np.bincount(lab.ravel())
    counts[0] = 0
    return lab == int(np.argmax(counts))


def random_pairs(
    cm: Costmap,
    model: CostModel,
    count: int,
    min_cells: float,
    seed: int,
    main: np.ndarray | None = None,
) -> list:
    rng = np.random.default_rng(seed)
    if main is None:
        main = main_region(cm, model)
    cells = np.argwhere(main & (cm.costs == 0))
    out = []
    tries = 0
    while len(out) < count and tries < 1000 * count:
        tries += 1
        a, b = cells[rng.integers(len(cells), size=2)]
        if np.hypot(*(a - b).astype(float)) >= min_cells:
            out.append(((int(a[0]), int(a[1])), (int(b[0]), int(b[1]))))
    if len(out) < count:
        raise ValueError(f"found {len(out)} of {count} pairs {min_cells:g} cells apart "
                         f"in {tries} tries")
    return out


def corner_pairs(cm: Costmap, main: np.ndarray) -> dict:
    h, w = cm.shape
    c = {
        k: nearest_passable(cm, rc, main)
        for k, rc in {
            "sw": (0, 0),
            "se": (0, w - 1),
            "nw": (h - 1, 0),
            "ne": (h - 1, w - 1),
        }.items()
    }
    return {"corner sw-ne": (c["sw"], c["ne"]), "corner nw-se": (c["nw"], c["se"])}


def build_maps(quick: bool) -> list[BenchMap]:
    maps = []
    name, cm, queries = warehouse_costmap()
    model = CostModel.thesis()
    main = main_region(cm, model)
    named = corner_pairs(cm, main)
    for q, (sxy, gxy) in queries.items():
        named[f"thesis {q}"] = (
            tuple(int(v) for v in cm.world_to_cell(sxy)),
            tuple(int(v) for v in cm.world_to_cell(gxy)),
        )
    if not queries:
        named["aisle-to-aisle"] = ((123, 100), (455, 900))  # first to last aisle of the stand-in
    maps.append(
        BenchMap(name, cm, model, random_pairs(cm, model, 20, 600.0, seed=0, main=main), named)
    )
    uniform = CostModel.uniform()
    for m in MOVINGAI_MAPS[:1] if quick else MOVINGAI_MAPS:
        occ = read_movingai_map(DATA / f"{m}.map")
        mcm = Costmap.from_occupancy(occ, inflation=ThesisInflation(radius=0))
        diag = float(np.hypot(*occ.shape))
        mmain = main_region(mcm, uniform)
        maps.append(
            BenchMap(
                m,
                mcm,
                uniform,
                random_pairs(mcm, uniform, 20, diag / 3, seed=0, main=mmain),
                corner_pairs(mcm, mmain),
            )
        )
    return maps


def time_planner(bm: BenchMap, planner: str, pairs: list, repeats: int, lm: Landmarks | None):
    """Median seconds, expansions and costs of row ``planner`` on ``pairs``."""
    t = time_row(ROWS[planner], bm.costmap, pairs, repeats, cost_model=bm.model, landmarks=lm)
    return t.seconds, t.expansions, t.costs


def scipy_times(bm: BenchMap, pairs: list, repeats: int):
    csr = planners.to_csgraph(bm.costmap, bm.model)
    w = bm.costmap.shape[1]
    times, costs = [], []
    for s, g in pairs:
        seconds, d = scipy_field(csr, s, w, repeats)
        times.append(seconds)
        costs.append(float(d[g[0] * w + g[1]]))
    return np.array(times), np.array(costs), csr


def fmt_ms(x: float) -> str:
    return f"{x * 1e3:.3f}" if x < 0.1 else f"{x * 1e3:.1f}"


def run_map(bm: BenchMap, repeats: int, bar: tqdm) -> tuple[list[list[str]], dict]:
    rows: list[list[str]] = []
    facts: dict = {"map": bm.name}
    lm = Landmarks.build(bm.costmap, bm.model)  # cold: compiles on first map only
    t0 = time.perf_counter()
    lm = Landmarks.build(bm.costmap, bm.model)
    facts["landmark_seconds"] = time.perf_counter() - t0
    facts["landmark_mib"] = lm.nbytes / 2**20
    facts["landmark_bound_mib"] = 8 * bm.costmap.costs.size * lm.count / 2**20
    facts["landmarks"] = lm.count
    # Warm every kernel on this map before timing.
    for p in PLANNER_ROWS:
        time_planner(bm, p, bm.random_pairs[:1], 1, lm)
    sp_t, sp_c, csr = scipy_times(bm, bm.random_pairs, max(1, repeats // 2))
    facts["scipy_median"] = float(np.median(sp_t))
    # Our Dijkstra filling a whole table against scipy's, same sources.
    ours = []
    for s, _ in bm.random_pairs[:5]:
        t0 = time.perf_counter()
        planners.distance_field(bm.costmap, s, cost_model=bm.model)
        ours.append(time.perf_counter() - t0)
    facts["field_median"] = float(np.median(ours))
    facts["field_scipy_median"] = float(np.median(sp_t[:5]))
    for p in PLANNER_ROWS:
        t, e, c = time_planner(bm, p, bm.random_pairs, repeats, lm)
        gap = float(np.max(np.abs(c - sp_c) / sp_c))
        facts[p] = {
            "median": float(np.median(t)),
            "p95": float(np.percentile(t, 95)),
            "expansions": float(np.median(e)),
            "gap": gap,
        }
        rows.append(
            [
                bm.name,
                "20 random",
                p,
                fmt_ms(np.median(t)),
                fmt_ms(np.percentile(t, 95)),
                f"{np.median(e):.0f}",
                f"{np.mean(c):.2f}",
                f"{gap:.1e}",
                f"{np.median(sp_t) / np.median(t):.0f}x",
            ]
        )
        bar.update(1)
    for qname, (s, g) in bm.named_pairs.items():
        opt = None
        for p in PLANNER_ROWS:
            t, e, c = time_planner(bm, p, [(s, g)], repeats, lm)
            if opt is None:
                d = scipy_dijkstra(csr, indices=s[0] * bm.costmap.shape[1] + s[1])
                opt = float(d[g[0] * bm.costmap.shape[1] + g[1]])
            rows.append(
                [
                    bm.name,
                    qname,
                    p,
                    fmt_ms(t[0]),
                    "",
                    f"{e[0]:.0f}",
                    f"{c[0]:.2f}",
                    f"{abs(c[0] - opt) / opt:.1e}",
                    f"{np.median(sp_t) / t[0]:.0f}x",
                ]
            )
        bar.update(1)
    return rows, facts


def cold_start(cold: bool) -> float:
    """Seconds for `import planners` plus a first mlb_astar query, in a fresh process.

    ``cold=True`` points numba at an empty cache folder, so everything compiles.
    """
    code = (
        "import time; t0 = time.perf_counter(); import numpy as np, planners; "
        "occ = np.zeros((64, 64), bool); occ[10:50, 30] = True; "
        "cm = planners.Costmap.from_occupancy(occ); planners.mlb_astar(cm, (32, 2), (32, 60)); "
        "print(time.perf_counter() - t0)"
    )
    env = dict(os.environ)
    if cold:
        env["NUMBA_CACHE_DIR"] = tempfile.mkdtemp(prefix="numba-cold-")
    out = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True, cwd=ROOT
    )
    return float(out.stdout.strip().splitlines()[-1])


def landmark_sweep(bm: BenchMap, repeats: int) -> list[list[str]]:
    rows = []
    configs = [(s, k) for s in ("sectors", "farthest") for k in (8, 16, 24, 32)]
    for strategy, count in tqdm(configs, desc="landmark sweep", leave=False):
        t0 = time.perf_counter()
        lm = Landmarks.build(bm.costmap, bm.model, count=count, strategy=strategy)
        prep = time.perf_counter() - t0
        t, e, _ = time_planner(bm, "mlb_astar", bm.random_pairs, repeats, lm)
        rows.append(
            [
                strategy,
                str(count),
                fmt_ms(np.median(t)),
                fmt_ms(np.percentile(t, 95)),
                f"{np.median(e):.0f}",
                f"{prep:.2f}",
                f"{lm.nbytes / 2**20:.0f}",
            ]
        )
    return rows


def _landmark_spec(text: str) -> tuple[str, int]:
    """``STRATEGY:COUNT`` (``coverage:24``) for ``--landmarks``."""
    strategy, _, count = text.partition(":")
    if strategy not in planners.LANDMARK_STRATEGIES or not count.isdigit() or int(count) < 1:
        raise argparse.ArgumentTypeError(
            f"expected STRATEGY:COUNT with a strategy of {planners.LANDMARK_STRATEGIES} and "
            f"a count >= 1, got {text!r}")
    return strategy, int(count)


def _stages_spec(text: str) -> tuple[tuple[str, int | None], ...]:
    """``KIND[:BUDGET],...`` (``nba:5,uni``) for ``--stages``: MLB A*'s search stages."""
    stages: list[tuple[str, int | None]] = []
    for part in text.split(","):
        kind, _, budget = part.partition(":")
        if kind not in ("uni", "nba") or (budget and not budget.isdigit()):
            raise argparse.ArgumentTypeError(
                f"expected KIND[:BUDGET],... with kinds 'uni' or 'nba' and whole budgets "
                f"(the last without one), got {text!r}")
        stages.append((kind, int(budget) if budget else None))
    if stages[-1][1] is not None:
        raise argparse.ArgumentTypeError(f"the last stage takes no budget, got {text!r}")
    return tuple(stages)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="one Moving AI map, fewer repeats")
    ap.add_argument(
        "--repeats", type=int, default=None, help="repeats per query (default 7, quick 3)"
    )
    ap.add_argument("--sweep", action="store_true", help="also sweep landmark count and strategy")
    ap.add_argument("--suite", action="store_true",
                    help="only the suite of maps of many structures (benchmarks/planner_suite.py)")
    ap.add_argument("--landmarks", type=_landmark_spec, default=None, metavar="STRATEGY:COUNT",
                    help="the suite with these landmark tables instead of MLB A*'s default "
                         "(e.g. coverage:24; sectors:16 is the former default)")
    ap.add_argument("--stages", type=_stages_spec, default=None, metavar="KIND[:BUDGET],...",
                    help="the suite with these MLB A* search stages instead of the default "
                         "(one-sided: uni; e.g. nba:5,uni: NBA* for 5 x octile, then the "
                         "one-sided search, the former default)")
    args = ap.parse_args(argv)
    if args.suite:
        from benchmarks.planner_suite import report, run_suite

        with (planners.search_stages(args.stages) if args.stages is not None
              else contextlib.nullcontext()):
            figures = run_suite(quick=args.quick, repeats=args.repeats or 3,
                                landmarks=args.landmarks)
        print(report(figures, args.landmarks, args.stages))
        return 0
    if args.landmarks is not None or args.stages is not None:
        ap.error("--landmarks and --stages go with --suite")
    repeats = args.repeats or (3 if args.quick else 7)
    maps = build_maps(args.quick)
    all_rows, all_facts = [], []
    total = sum(len(PLANNER_ROWS) + len(m.named_pairs) for m in maps)
    with tqdm(total=total, desc="planner benchmark", leave=False) as bar:
        for bm in maps:
            rows, facts = run_map(bm, repeats, bar)
            all_rows += rows
            all_facts.append(facts)
    header = [
        "map",
        "queries",
        "planner",
        "median ms",
        "p95 ms",
        "expanded (median)",
        "cost (mean)",
        "max gap to scipy",
        "speed-up vs scipy",
    ]
    print("## Query times (JIT warm; scipy = single-source Dijkstra on a prebuilt CSR graph)\n")
    print(markdown(header, all_rows))
    print("\n## Preprocessing and full distance tables\n")
    prow = [
        [
            f["map"],
            str(f["landmarks"]),
            f"{f['landmark_seconds']:.3f}",
            f"{f['landmark_mib']:.1f} (bound {f['landmark_bound_mib']:.1f})",
            fmt_ms(f["field_median"]),
            fmt_ms(f["field_scipy_median"]),
        ]
        for f in all_facts
    ]
    print(
        markdown(
            [
                "map",
                "landmarks",
                "landmark build s",
                "table MiB",
                "our Dijkstra full table ms",
                "scipy full table ms",
            ],
            prow,
        )
    )
    big = all_facts[0]
    m = big["mlb_astar"]
    print(f"\n## Targets on {big['map']} (20 random pairs)\n")
    print(check("MLB A* median <= 1 ms", m["median"] <= 1e-3, f"{m['median'] * 1e3:.3f} ms"))
    print(check("MLB A* p95 <= 5 ms", m["p95"] <= 5e-3, f"{m['p95'] * 1e3:.3f} ms"))
    sp = big["scipy_median"] / m["median"]
    print(check("MLB A* >= 60x faster than scipy (median)", sp >= 60, f"{sp:.0f}x"))
    ratio = m["expansions"] / big["astar"]["expansions"]
    print(check("MLB A* expansions <= 1/10 of A*", ratio <= 0.1, f"{ratio:.3f}"))
    print(
        check(
            "landmark preprocessing <= 1 s",
            big["landmark_seconds"] <= 1.0,
            f"{big['landmark_seconds']:.3f} s",
        )
    )
    print(
        check(
            "landmark memory <= 8 B x cells x landmarks",
            big["landmark_mib"] <= big["landmark_bound_mib"] + 1e-9,
            f"{big['landmark_mib']:.1f} MiB",
        )
    )
    print(
        check(
            "our full Dijkstra faster than scipy's",
            big["field_median"] < big["field_scipy_median"],
            f"{big['field_median'] * 1e3:.1f} ms vs {big['field_scipy_median'] * 1e3:.1f} ms",
        )
    )
    gaps = max(f[p]["gap"] for f in all_facts for p in PLANNER_ROWS[:4])
    print(
        check("exact planners' cost equals scipy's (1e-9 rel)", gaps <= 1e-9, f"max gap {gaps:.1e}")
    )
    if not args.quick:
        cold_start(False)  # make sure the cache is filled
        warm = float(np.median([cold_start(False) for _ in range(3)]))
        cold = cold_start(True)
        print(check("cold start, warm numba cache <= 1.5 s", warm <= 1.5, f"{warm:.2f} s"))
        print(check("cold start, empty numba cache < 15 s", cold < 15, f"{cold:.2f} s"))
    if args.sweep:
        print(f"\n## Landmark count and strategy on {big['map']}\n")
        print(
            markdown(
                ["strategy", "count", "median ms", "p95 ms", "expanded", "build s", "MiB"],
                landmark_sweep(maps[0], repeats),
            )
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
