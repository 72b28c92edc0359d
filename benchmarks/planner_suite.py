"""The planner suite: MLB A* on maps of many structures, none of them tuned on.

``python -m benchmarks.planners --suite`` prints a table per map and a summary. Maps: the
thesis warehouse at 0.05 m; ten ``random`` warehouses at 0.05 m (seeds 1000-1009, never
used for tuning); ``open`` and ``corridors``; the thesis warehouse tiled 2 x 2 (1200 x 2000);
the four Moving AI warehouse maps, den520d and brc202d (uniform model, their convention:
no corner cutting); the two TurtleBot3 maps; a generated maze (long walls, few openings).
Our warehouses run under the thesis model and the uniform model, the TurtleBot3 maps and the
maze under the thesis model.

Each map gets 30 seeded random pairs of free cells at least 30 m apart (at least half the
map's diagonal where that is shorter). Per query: expansions per path cell; the wall-clock
time of ``planners.plan`` with default options (smoothing included); the search's own time
(``PlanResult.seconds``); and scipy's one-source Dijkstra on a prebuilt CSR graph of the
same graph, timed in the same run, for the speed-up.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass

import numpy as np
from scipy.sparse.csgraph import dijkstra as scipy_dijkstra
from tqdm import tqdm

import planners
import warehouses
from benchmarks._report import check, markdown
from benchmarks.planners import DATA, MOVINGAI_MAPS, main_region, random_pairs
from planners import Costmap, CostModel, Landmarks, ThesisInflation

ROS_MAPS = DATA.parent / "ros_maps"
RANDOM_SEEDS = tuple(range(1000, 1010))
PAIRS = 30
MIN_DISTANCE = 30.0  # [m]
#: The issue's targets: expansions per path cell, speed-up over scipy, overhead.
TARGETS = {"exp_median": 2.0, "exp_p95": 5.0, "exp_max": 20.0,
           "speedup_median": 150.0, "speedup_p5": 40.0, "overhead": 0.20}


@dataclass(frozen=True)
class SuiteMap:
    name: str
    costmap: Costmap
    model: CostModel
    min_cells: float


def maze_occupancy(rows: int = 12, cols: int = 20, cell: int = 50, wall: int = 6,
                   seed: int = 0) -> np.ndarray:
    """A perfect maze (randomised depth-first search): ``rows x cols`` rooms of ``cell``
    pixels, walls ``wall`` pixels thick, one opening between connected rooms."""
    rng = np.random.default_rng(seed)
    h, w = rows * cell + wall, cols * cell + wall
    occ = np.ones((h, w), bool)
    seen = np.zeros((rows, cols), bool)
    stack = [(0, 0)]
    seen[0, 0] = True

    def room(r: int, c: int) -> tuple[slice, slice]:
        return (slice(r * cell + wall, (r + 1) * cell), slice(c * cell + wall, (c + 1) * cell))

    occ[room(0, 0)] = False
    while stack:
        r, c = stack[-1]
        nxt = [(r + dr, c + dc) for dr, dc in ((1, 0), (-1, 0), (0, 1), (0, -1))
               if 0 <= r + dr < rows and 0 <= c + dc < cols and not seen[r + dr, c + dc]]
        if not nxt:
            stack.pop()
            continue
        nr, nc = nxt[int(rng.integers(len(nxt)))]
        seen[nr, nc] = True
        occ[room(nr, nc)] = False
        # knock down the wall between the two rooms
        r0, r1 = min(r, nr) * cell + wall, (max(r, nr) + 1) * cell
        c0, c1 = min(c, nc) * cell + wall, (max(c, nc) + 1) * cell
        occ[r0:r1, c0:c1] = False
        stack.append((nr, nc))
    return occ


def pair_distance(costmap: Costmap, model: CostModel, metres: float = MIN_DISTANCE) -> float:
    """``metres`` in cells, or half the diagonal of the main free region's bounding box where
    that is shorter (a small map, or a small floor inside a large image)."""
    rows, cols = np.nonzero(main_region(costmap, model) & (costmap.costs == 0))
    extent = float(np.hypot(rows.max() - rows.min() + 1, cols.max() - cols.min() + 1))
    return min(metres / costmap.resolution, 0.5 * extent)


def _ours(name: str, costmap: Costmap, uniform: bool = True) -> Iterator[SuiteMap]:
    min_cells = pair_distance(costmap, CostModel.thesis())
    yield SuiteMap(f"{name} [thesis]", costmap, CostModel.thesis(), min_cells)
    if uniform:
        yield SuiteMap(f"{name} [uniform]", costmap, CostModel.uniform(), min_cells)


def suite_maps(quick: bool = False) -> Iterator[Callable[[], list[SuiteMap]]]:
    """Builders of the suite's maps (one builder per map, so only one is in memory)."""

    def layout(name: str, seed: int | None = None) -> Callable[[], list[SuiteMap]]:
        def build() -> list[SuiteMap]:
            cm = warehouses.generate(name, seed=seed).to_costmap(0.05, 5)
            label = name if seed is None else f"{name} {seed}"
            return list(_ours(f"{label} {cm.shape[0]}x{cm.shape[1]}", cm))
        return build

    def tiled() -> list[SuiteMap]:
        occ = warehouses.generate("thesis").to_occupancy(0.05)
        cm = Costmap.from_occupancy(np.tile(occ, (2, 2)), resolution=0.05,
                                    inflation=ThesisInflation(radius=5))
        return list(_ours("thesis tiled 2x2 1200x2000", cm))

    def movingai(name: str) -> Callable[[], list[SuiteMap]]:
        def build() -> list[SuiteMap]:
            occ = warehouses.read_movingai_map(DATA / f"{name}.map")
            cm = Costmap.from_occupancy(occ, inflation=ThesisInflation(radius=0))
            return [SuiteMap(f"{name} [uniform]", cm, CostModel.uniform(),
                             pair_distance(cm, CostModel.uniform(), np.inf))]
        return build

    def ros(name: str) -> Callable[[], list[SuiteMap]]:
        def build() -> list[SuiteMap]:
            cm = warehouses.load_map(ROS_MAPS / f"{name}.yaml").to_costmap(inflation_cells=5)
            return list(_ours(name, cm, uniform=False))
        return build

    def maze() -> list[SuiteMap]:
        cm = Costmap.from_occupancy(maze_occupancy(), resolution=0.05,
                                    inflation=ThesisInflation(radius=5))
        return list(_ours(f"maze {cm.shape[0]}x{cm.shape[1]}", cm, uniform=False))

    yield layout("thesis")
    for seed in RANDOM_SEEDS[: 2 if quick else None]:
        yield layout("random", seed)
    if quick:
        yield movingai("brc202d")
        yield maze
        return
    yield layout("open")
    yield layout("corridors")
    yield tiled
    for name in (*MOVINGAI_MAPS, "den520d", "brc202d"):
        yield movingai(name)
    for name in ("turtlebot3_world", "turtlebot3_navigation2_map"):
        yield ros(name)
    yield maze


@dataclass
class MapFigures:
    name: str
    cells: int
    exp_per_cell: np.ndarray
    wall: np.ndarray
    search: np.ndarray
    speedup: np.ndarray
    landmark_seconds: float
    landmark_mib: float
    landmark_count: int
    gap: float
    #: CPU seconds of the build, all threads (on a loaded machine the wall clock is not the
    #: build's; on 2 quiet cores the wall is between half of this and all of it)
    landmark_cpu: float = float("nan")


def measure(sm: SuiteMap, repeats: int, pairs: int = PAIRS, seed: int = 0,
            landmarks: tuple[str, int] | None = None) -> MapFigures:
    """Every figure of one map: default planner, default options, JIT warm; with
    ``landmarks`` (strategy, count) MLB A* gets those tables instead of its default ones."""
    cm, model = sm.costmap, sm.model
    main = main_region(cm, model)
    qs = random_pairs(cm, model, pairs, sm.min_cells, seed=seed, main=main)
    strategy, count = landmarks or (planners.planning.DEFAULT_STRATEGY,
                                    planners.planning.DEFAULT_LANDMARKS)
    Landmarks.build(cm, model, count=count, strategy=strategy)  # graph and JIT warm
    # the landmark build of this map, timed on a fresh build
    t0, c0 = time.perf_counter(), time.process_time()
    lm = Landmarks.build(cm, model, count=count, strategy=strategy)
    lm_seconds, lm_cpu = time.perf_counter() - t0, time.process_time() - c0
    given = {} if landmarks is None else {"landmarks": lm}
    planners.plan(cm, qs[0][0], qs[0][1], cost_model=model, **given)  # default tables, JIT
    csr = planners.to_csgraph(cm, model)
    w = cm.shape[1]
    exp, wall, search, speed, gaps = [], [], [], [], []
    for s, g in qs:
        ts, ss = [], []
        for _ in range(repeats):
            t0 = time.perf_counter()
            r = planners.plan(cm, s, g, cost_model=model, **given)
            ts.append(time.perf_counter() - t0)
            ss.append(r.seconds)
        t0 = time.perf_counter()
        d = scipy_dijkstra(csr, indices=s[0] * w + s[1])
        sp = time.perf_counter() - t0
        opt = float(d[g[0] * w + g[1]])
        gaps.append(abs(r.cost - opt) / opt)
        exp.append(r.expansions / len(r.path))
        wall.append(float(np.median(ts)))
        search.append(float(np.median(ss)))
        speed.append(sp / wall[-1])
    return MapFigures(sm.name, cm.costs.size, np.array(exp), np.array(wall), np.array(search),
                      np.array(speed), lm_seconds, lm.nbytes / 2**20, lm.count, max(gaps),
                      lm_cpu)


def _ms(x: float) -> str:
    return f"{x * 1e3:.3f}" if x < 0.1 else f"{x * 1e3:.1f}"


def row(f: MapFigures) -> list[str]:
    e, t, k, s = f.exp_per_cell, f.wall, f.search, f.speedup
    over = np.median((t - k) / k)
    return [
        f.name,
        f"{np.median(e):.2f} / {np.percentile(e, 95):.2f} / {e.max():.1f}",
        f"{_ms(np.median(t))} / {_ms(np.percentile(t, 95))} / {_ms(t.max())}",
        f"{_ms(np.median(k))}",
        f"{100 * over:.0f} %",
        f"{np.median(s):.0f}x / {np.percentile(s, 5):.0f}x",
        f"{f.landmark_seconds:.2f} s ({f.landmark_cpu:.2f} s CPU), {f.landmark_mib:.0f} MiB "
        f"({f.landmark_count})",
        f"{f.gap:.0e}",
    ]


HEADER = [
    "map [model]",
    "expansions / path cell: median / p95 / max",
    "plan ms: median / p95 / max",
    "search ms (median)",
    "outside the search (median)",
    "vs scipy: median / p5",
    "landmarks: build (CPU, all threads), memory (count)",
    "max cost gap",
]


def targets(f: MapFigures) -> dict[str, bool]:
    e, s = f.exp_per_cell, f.speedup
    return {
        "expansions median <= 2": bool(np.median(e) <= TARGETS["exp_median"]),
        "expansions p95 <= 5": bool(np.percentile(e, 95) <= TARGETS["exp_p95"]),
        "expansions max <= 20": bool(e.max() <= TARGETS["exp_max"]),
        "speed-up median >= 150x": bool(np.median(s) >= TARGETS["speedup_median"]),
        "speed-up p5 >= 40x": bool(np.percentile(s, 5) >= TARGETS["speedup_p5"]),
    }


def run_suite(quick: bool = False, repeats: int = 3,
              landmarks: tuple[str, int] | None = None) -> list[MapFigures]:
    """Every map's figures (with ``landmarks``: see :func:`measure`); each map's row goes to
    stderr as soon as it is measured."""
    builders = list(suite_maps(quick))
    figures: list[MapFigures] = []
    with tqdm(total=len(builders), desc="planner suite", leave=False) as bar:
        for build in builders:
            for sm in build():
                figures.append(measure(sm, repeats, landmarks=landmarks))
                bar.write("| " + " | ".join(row(figures[-1])) + " |", file=sys.stderr)
            bar.update(1)
    return figures


def report(figures: list[MapFigures], landmarks: tuple[str, int] | None = None,
           stages: tuple[tuple[str, int | None], ...] | None = None) -> str:
    but = ([] if landmarks is None else [f"{landmarks[1]} {landmarks[0]!r} landmarks"]) + (
        [] if stages is None else [f"stages {stages}"])
    what = "default options" + (f" but {' and '.join(but)}" if but else "")
    lines = [f"## Planner suite: mlb_astar, {what}, 30 random pairs per map\n",
             markdown(HEADER, [row(f) for f in figures]), ""]
    met = {f.name: targets(f) for f in figures}
    lines.append("### Targets: maps meeting each\n")
    for key in next(iter(met.values())):
        ok = [n for n, m in met.items() if m[key]]
        miss = [n for n, m in met.items() if not m[key]]
        which = ((f"; met on: {', '.join(ok)}" if ok else "") if len(ok) < len(miss)
                 else f"; missed on: {', '.join(miss)}" if miss else "")
        lines.append(check(key, not miss, f"{len(ok)} of {len(met)} maps{which}"))
    big = [f for f in figures if 500_000 <= f.cells <= 700_000]
    if big:
        over = max(float(np.median((f.wall - f.search) / f.search)) for f in big)
        lines.append(check("outside the search <= 20 % of it (median, 600 x 1000 maps)",
                           over <= TARGETS["overhead"], f"worst {100 * over:.0f} %"))
        prep = max(f.landmark_seconds for f in big)
        cpu = max(f.landmark_cpu for f in big)
        lines.append(check("landmark build <= 1.5 s on 600 x 1000", prep <= 1.5,
                           f"worst {prep:.2f} s wall, {cpu:.2f} s CPU (all threads)"))
    gap = max(f.gap for f in figures)
    lines.append(check("exact: cost equals scipy's (1e-9 rel)", gap <= 1e-9, f"max gap {gap:.0e}"))
    return "\n".join(lines)
