"""Benchmark of the ``"mapf"`` fleet coordination alone (no env): planning time per
tick, update time per tick, tasks per robot-hour, overlaps and deadlocks, with the
kinematic robots of ``tests/mlb_nav_env/fleet/kinematic_sim.py``.

Run ``python -m benchmarks.fleet_coordination`` (about 3 minutes on 2 cores):

- the coarse grid's coverage of the free floor on the thesis warehouse and on ``random``
  layouts (seeds 0-4) at cell sizes 0.75, 0.8, 0.9 and 1.0 m;
- the thesis warehouse at N = 5, 10, 20, 40 (``--robots``), ``--seeds`` seeded episodes of
  ``--seconds`` simulated seconds each, with "steady" robots (0.8-1.2 m/s, every move
  made) and "delayed" ones (0.1-1.5 m/s, 30 % of moves dropped, 1-5 s stalls);
- the ``random`` layouts at N = 20;
- the distance oracles: the time to make one goal's row (exact BFS against MLB A*'s
  landmark bound) and the tasks per robot-hour each gives at N = 20.

Planning ms per tick counts every tick (a tick that plans nothing counts 0 ms); update ms
is the whole ``update`` call (progress, release, planning, directives).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
from tqdm import tqdm

import warehouses
from benchmarks._report import check, markdown
from mlb_nav_env.fleet.coordination import (
    DistanceOracle,
    FleetMap,
    build_coarse_grid,
    coverage,
    make_coordinator,
)

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "mlb_nav_env" / "fleet"))
from kinematic_sim import KinematicSim  # noqa: E402

RESOLUTION = 0.05  # [m/cell], the env's default
RADIUS = 0.3  # [m], the env's default robot radius
PROFILES = {
    "steady": {"drop": 0.0, "speed": (0.8, 1.2), "stall_rate": 0.0},
    "delayed": {"drop": 0.3, "speed": (0.1, 1.5), "stall_rate": 0.002},
}


def fleet_map(name: str, seed: int | None = None) -> FleetMap:
    lay = warehouses.generate(name, seed=seed)
    return FleetMap(lay.to_occupancy(RESOLUTION), RESOLUTION, (0.0, 0.0), RADIUS)


def run(fm: FleetMap, n: int, seed: int, seconds: float, profile: str,
        **options: object) -> dict:
    c = make_coordinator("mapf", **options)
    sim = KinematicSim(c, fm, n, seed, **PROFILES[profile])
    wall: list[float] = []
    update = c.update

    def timed(p, t):
        t0 = time.perf_counter()
        d = update(p, t)
        wall.append((time.perf_counter() - t0) * 1e3)
        return d

    c.update = timed
    rep = sim.run(seconds)
    return {"plan": np.asarray(rep.planning_ms), "update": np.asarray(wall),
            "tasks": int(rep.completions.sum()), "overlaps": rep.overlaps,
            "hits": rep.obstacle_hits, "deadlocks": rep.deadlocks,
            "robot_h": n * seconds / 3600.0, "min_gap": rep.min_gap}


def summarise(runs: list[dict]) -> dict:
    plan = np.concatenate([r["plan"] for r in runs])
    upd = np.concatenate([r["update"] for r in runs])
    return {"plan_med": float(np.median(plan)), "plan_p95": float(np.percentile(plan, 95)),
            "plan_max": float(plan.max()), "upd_med": float(np.median(upd)),
            "upd_p95": float(np.percentile(upd, 95)),
            "tph": sum(r["tasks"] for r in runs) / sum(r["robot_h"] for r in runs),
            "overlaps": sum(r["overlaps"] for r in runs),
            "hits": sum(r["hits"] for r in runs),
            "deadlocks": sum(r["deadlocks"] for r in runs),
            "min_gap": min(r["min_gap"] for r in runs)}


def row(label: list[str], s: dict) -> list[str]:
    return [*label, f"{s['plan_med']:.3f}", f"{s['plan_p95']:.3f}", f"{s['plan_max']:.2f}",
            f"{s['upd_med']:.3f}", f"{s['upd_p95']:.3f}", f"{s['tph']:.1f}",
            str(s["overlaps"] + s["hits"]), f"{s['min_gap']:.3f}", str(s["deadlocks"])]


HEADER = ["plan ms/tick median", "p95", "max", "update ms/tick median", "p95",
          "tasks / robot-hour", "overlaps + shelf hits", "closest centres m", "deadlocks"]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--robots", default="5,10,20,40")
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--seconds", type=float, default=120.0)
    ap.add_argument("--quick", action="store_true", help="N = 10, 40; 1 seed; 60 s")
    args = ap.parse_args(argv)
    robots = [int(v) for v in args.robots.split(",")]
    seeds, seconds = args.seeds, args.seconds
    if args.quick:
        robots, seeds, seconds = [10, 40], 1, 60.0
    thesis = fleet_map("thesis")
    randoms = [fleet_map("random", s) for s in range(5)]

    print("## Coarse grid coverage\n")
    rows = []
    for size in (0.75, 0.8, 0.9, 1.0):
        cov = [coverage(fm, build_coarse_grid(fm, size)) for fm in [thesis, *randoms]]
        tol = (size - 2 * RADIUS) / 2
        rows.append([f"{size:.2f}", f"{tol:.3f}", str(cov[0].n_cells),
                     f"{cov[0].of_free:.0%}", f"{cov[0].of_disc:.0%}",
                     f"{np.mean([c.of_free for c in cov[1:]]):.0%}",
                     f"{np.mean([c.of_disc for c in cov[1:]]):.0%}"])
    print(markdown(["cell m", "tolerance m", "thesis cells", "thesis: of free floor",
                    "of floor a disc fits", "random 0-4: of free floor",
                    "of floor a disc fits"], rows))

    # warm the kernels (compilation stays out of the timings)
    run(thesis, 4, 0, 5.0, "steady")
    results = {}
    jobs = [(p, n, s) for p in PROFILES for n in robots for s in range(seeds)]
    jobs += [("random", 20, s) for s in range(seeds)]
    for prof, n, s in tqdm(jobs, desc="episodes", file=sys.stderr):
        if prof == "random":
            r = run(randoms[s % 5], n, s, seconds, "steady")
        else:
            r = run(thesis, n, s, seconds, prof)
        results.setdefault((prof, n), []).append(r)

    print(f"\n## Thesis warehouse, {seeds} seeds x {seconds:.0f} s per row\n")
    rows = [row([prof, str(n)], summarise(results[(prof, n)]))
            for prof in PROFILES for n in robots]
    rows.append(row(["steady, random layouts 0-4", "20"],
                     summarise(results[("random", 20)])))
    print(markdown(["robots", "N", *HEADER], rows))

    print("\n## Distance oracles (thesis, 0.8 m cells)\n")
    grid = build_coarse_grid(thesis, 0.8)
    rng = np.random.default_rng(0)
    goals = rng.integers(grid.n_cells, size=200)
    rows = []
    for kind in ("bfs", "landmarks"):
        o = DistanceOracle(grid, kind)
        o.row(0)
        o = DistanceOracle(grid, kind)
        t0 = time.perf_counter()
        for g in goals.tolist():
            o.row(g)
        per_row = (time.perf_counter() - t0) / len(goals) * 1e3
        s = summarise([run(thesis, 20, k, seconds, "steady", oracle=kind)
                       for k in range(seeds)])
        rows.append([kind, f"{per_row:.3f}", f"{s['tph']:.1f}", f"{s['plan_med']:.3f}",
                     f"{s['plan_p95']:.3f}"])
    print(markdown(["oracle", "ms per new goal", "tasks / robot-hour (N = 20, steady)",
                    "plan ms/tick median", "p95"], rows))

    s40 = [summarise(results[(p, 40)]) for p in PROFILES if (p, 40) in results]
    if s40:
        med = max(s["plan_med"] for s in s40)
        p95 = max(s["plan_p95"] for s in s40)
        bad = sum(s["overlaps"] + s["hits"] + s["deadlocks"] for s in s40)
        print()
        print(check("planning at N = 40: median <= 10 ms per tick", med <= 10,
                    f"{med:.3f} ms"))
        print(check("planning at N = 40: p95 <= 50 ms per tick", p95 <= 50, f"{p95:.3f} ms"))
        print(check("zero overlaps, shelf hits and deadlocks", bad == 0, f"{bad}"))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
