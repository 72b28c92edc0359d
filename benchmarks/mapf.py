"""MAPF benchmark: the Moving AI warehouse maps and 32 x 32 maps, every solver, every
solution validated.

Run ``python -m benchmarks.mapf`` (the full run, about 15 minutes on 2 cores) or
``--quick`` (one warehouse map, N <= 200, 2 s limit; about a minute). Instances are the
first N lines of each ``.scen`` file (as many as it holds). Each solve has its own time
limit (``--time-limit``, default 10 s) and its result is checked by
:func:`planners.mapf.validate`; an invalid solution is counted, reported and fails the run.

Where a solver stops scaling: ``prioritized`` and ``cbs`` are not run at larger N on a
(map, scen) after they fail at a smaller one; ``lacam_star`` (which always uses its whole
time limit) runs at ``--star-agents`` only. ``--out FILE`` appends one JSON line per solve
as it goes; ``--report FILE`` prints the tables of a saved run.

``--compare-heuristics`` instead measures the two distance tables on the warehouse maps
(``-random-1``, N = 100, 400, 1000): the time to build them (exact: one BFS per goal;
landmarks: five BFS and the ALT bound per goal; the cache cleared first), and LaCAM with
each (seconds, solved, sum of costs over the exact lower bound).
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
from tqdm import tqdm

from benchmarks._report import check, markdown
from planners import mapf
from warehouses import read_movingai_map, read_scenarios

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT.parent / "shared" / "data" / "movingai"
WAREHOUSES = ("warehouse-10-20-10-2-1", "warehouse-10-20-10-2-2",
              "warehouse-20-40-10-2-1", "warehouse-20-40-10-2-2")
SCENS = ("random-1", "even-1")
SMALL_MAPS = ("random-32-32-20", "maze-32-32-2", "room-32-32-4")
AGENTS = (50, 100, 200, 400, 600, 800, 1000)
#: On the 32 x 32 maps; 0 = every line of the file.
SMALL_AGENTS = (5, 10, 20, 50, 100, 200, 0)
SOLVERS = ("pibt", "pibt_swap", "lacam", "lacam_star", "prioritized", "cbs")
#: Solvers skipped at larger N once they fail on a (map, scen).
STOP_AFTER_FAILURE = ("prioritized", "cbs")
#: Times [s] at which the LaCAM* curve is read.
CURVE_TIMES = (0.1, 0.3, 1.0, 3.0, 10.0)


@dataclass
class Row:
    """One solve. ``ratio`` is sum of costs / lower bound; ``steps`` PIBT's steps run."""

    map: str
    scen: str
    n: int
    solver: str
    solved: bool
    valid: bool
    seconds: float
    sum_of_costs: int
    lower_bound: int
    makespan: int
    stop: str
    steps: int
    history: list[tuple[float, int]]

    @property
    def ratio(self) -> float:
        return self.sum_of_costs / self.lower_bound if self.solved else float("nan")


def instance(name: str, scen: str, n: int):
    """Grid, starts and goals of the first ``n`` agents of ``name-scen.scen`` (0: all)."""
    grid = read_movingai_map(DATA / f"{name}.map")
    sc = read_scenarios(DATA / f"{name}-{scen}.scen")
    sc = sc[:n] if n else sc
    return grid, np.array([s.start for s in sc]), np.array([s.goal for s in sc])


def run_one(name: str, scen: str, n: int, solver: str, time_limit: float, seed: int) -> Row:
    grid, starts, goals = instance(name, scen, n)
    r = mapf.solve(grid, starts, goals, solver, time_limit=time_limit, seed=seed)
    valid = True
    if r.solved:
        try:
            mapf.validate(grid, starts, goals, r.paths)
        except mapf.ConflictError as e:  # counted and reported, never hidden
            valid = False
            print(f"INVALID {name} {scen} N={len(starts)} {solver}: {e}", file=sys.stderr)
    return Row(name, scen, len(starts), solver, r.solved and valid, valid, r.seconds,
               r.sum_of_costs, r.lower_bound, r.makespan, str(r.info.get("stop", "")),
               int(r.info.get("steps", 0)), [tuple(h) for h in r.history])


def plan_tasks(args) -> list[tuple[str, str, int, str]]:
    tasks = []
    for name in args.maps:
        scens = SCENS if name in WAREHOUSES else ("random-1",)
        counts = args.agents if name in WAREHOUSES else args.small_agents
        for scen in scens:
            n_file = len(read_scenarios(DATA / f"{name}-{scen}.scen"))
            ns = sorted({min(n, n_file) if n else n_file for n in counts})
            for solver in args.solvers:
                star = args.star_agents if name in WAREHOUSES else args.star_small_agents
                for n in ns:
                    if solver == "lacam_star" and n not in {min(s, n_file) for s in star}:
                        continue
                    tasks.append((name, scen, n, solver))
    return tasks


def fmt_cell(r: Row) -> str:
    if not r.valid:
        return "INVALID"
    if not r.solved:
        return f"✗ ({r.stop})"
    return f"{r.seconds:.2f} s · {r.ratio:.2f} · {r.makespan}"


def report(rows: list[Row], time_limit: float) -> str:
    out = []
    by = {(r.map, r.scen, r.n, r.solver): r for r in rows}
    for solver in SOLVERS:
        mine = [r for r in rows if r.solver == solver]
        if not mine:
            continue
        out.append(f"\n### {solver}\n\nCells: seconds · sum of costs / lower bound · makespan "
                   f"(✗: not solved within {time_limit:g} s, with the stop reason; blank: "
                   "not run).\n")
        keys = sorted({(r.map, r.scen) for r in mine},
                      key=lambda k: (k[0] not in WAREHOUSES, k))
        ns = sorted({r.n for r in mine})
        table = []
        for m, s in keys:
            cells = [fmt_cell(by[(m, s, n, solver)]) if (m, s, n, solver) in by else ""
                     for n in ns]
            if any(cells):
                table.append([f"{m} {s}", *cells])
        out.append(markdown(["instance", *[f"N={n}" for n in ns]], table))
    # summary
    table = []
    for solver in SOLVERS:
        mine = [r for r in rows if r.solver == solver]
        if not mine:
            continue
        ok = [r for r in mine if r.solved]
        table.append([
            solver, f"{len(ok)}/{len(mine)}",
            f"{statistics.median(r.seconds for r in ok):.3f}" if ok else "-",
            f"{statistics.median(r.ratio for r in ok):.3f}" if ok else "-",
            str(max((r.n for r in ok), default=0)),
            str(sum(not r.valid for r in mine)),
        ])
    out.append("\n### Summary\n")
    out.append(markdown(["solver", "solved", "median s (solved)", "median SoC/LB",
                         "largest N solved", "invalid"], table))
    # LaCAM* curve
    star = [r for r in rows if r.solver == "lacam_star" and r.map in WAREHOUSES]
    if star:
        out.append("\n### LaCAM* sum of costs / lower bound against time\n")
        table = []
        for r in sorted(star, key=lambda r: (r.map, r.scen, r.n)):
            cells = []
            for t in CURVE_TIMES:
                seen = [c for s, c in r.history if s <= t]
                late = t > 1.05 * r.seconds  # past this run's time limit
                cells.append(f"{seen[-1] / r.lower_bound:.3f}" if seen and not late else "-")
            table.append([f"{r.map} {r.scen}", str(r.n), *cells])
        out.append(markdown(["instance", "N", *[f"{t:g} s" for t in CURVE_TIMES]], table))
    # targets
    out.append("\n### Targets\n")
    wl = [r for r in rows if r.solver == "lacam" and r.map in WAREHOUSES]
    if wl:
        solved = sum(r.solved for r in wl)
        small = [r.seconds for r in wl if r.n <= 400 and r.solved]
        med = statistics.median(small) if small else float("inf")
        out.append(check("lacam solves every warehouse instance up to 1000 agents",
                         solved == len(wl) and all(r.seconds <= 10.0 for r in wl),
                         f"{solved}/{len(wl)} solved, slowest "
                         f"{max(r.seconds for r in wl):.2f} s"))
        out.append(check("lacam median <= 1 s at N <= 400", med <= 1.0,
                         f"median {med:.3f} s over {len(small)} instances"))
    s200 = [r for r in star if r.n == 200]
    if s200:
        worst = max(r.ratio for r in s200)
        out.append(check("lacam_star <= 1.3 x lower bound at N = 200 on each warehouse map",
                         all(r.solved for r in s200) and worst <= 1.3,
                         ", ".join(f"{r.map} {r.scen} {r.ratio:.3f}" for r in s200)))
    pibt = [r for r in rows if r.solver in ("pibt", "pibt_swap") and r.steps > 0]
    if pibt:
        per = [r.seconds / (r.n * r.steps) * 1e6 for r in pibt]
        plain = [r for r in pibt if r.solver == "pibt"]
        out.append(check("pibt well under 1 ms per agent per step", max(per) < 100.0,
                         f"median {statistics.median(per):.2f} us, worst {max(per):.2f} us "
                         f"per agent-step (pibt and pibt_swap, {len(pibt)} runs); pibt "
                         f"solved {sum(r.solved for r in plain)}/{len(plain)}"))
    invalid = sum(not r.valid for r in rows)
    out.append(check("zero invalid solutions", invalid == 0,
                     f"{invalid} invalid of {sum(r.solved or not r.valid for r in rows)} "
                     "returned solutions"))
    return "\n".join(out)


def compare_heuristics(maps, agents, time_limit: float, seed: int) -> str:
    """The heuristic comparison table (see the module docstring)."""
    import time


    rows = []
    tasks = [(m, n) for m in maps for n in agents]
    for name, n in tqdm(tasks, desc="heuristics", unit="instance"):
        grid, starts, goals = instance(name, "random-1", n)
        mapf.clear_cache()  # time the exact tables from scratch
        t0 = time.perf_counter()
        exact = mapf.make_problem(grid, starts, goals)
        t_exact = time.perf_counter() - t0
        t0 = time.perf_counter()
        mapf.make_problem(grid, starts, goals, heuristic="landmarks")
        t_alt = time.perf_counter() - t0
        cells = []
        for h in ("exact", "landmarks"):
            r = mapf.solve(grid, starts, goals, "lacam", time_limit=time_limit, seed=seed,
                           heuristic=h)
            if r.solved:
                mapf.validate(grid, starts, goals, r.paths)
                cells.append(f"{r.seconds:.2f} s · {r.sum_of_costs / exact.lower_bound:.2f}")
            else:
                cells.append(f"✗ ({r.info.get('stop', '')})")
        rows.append([name, str(len(starts)), f"{t_exact:.3f}", f"{t_alt:.3f}", *cells])
    return markdown(["map (random-1)", "N", "exact tables s", "landmark tables s",
                     "lacam, exact", "lacam, landmarks"], rows)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.mapf", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true",
                    help="one warehouse map (random-1), N in 50 100 200, 2 s limit")
    ap.add_argument("--maps", nargs="+", default=[*WAREHOUSES, *SMALL_MAPS])
    ap.add_argument("--agents", type=int, nargs="+", default=list(AGENTS),
                    help="agent counts on the warehouse maps")
    ap.add_argument("--small-agents", type=int, nargs="+", default=list(SMALL_AGENTS),
                    help="agent counts on the 32 x 32 maps (0: the whole file)")
    ap.add_argument("--solvers", nargs="+", default=list(SOLVERS), choices=SOLVERS)
    ap.add_argument("--star-agents", type=int, nargs="+", default=[200],
                    help="agent counts where lacam_star runs on the warehouse maps")
    ap.add_argument("--star-small-agents", type=int, nargs="+", default=[20, 100],
                    help="agent counts where lacam_star runs on the 32 x 32 maps")
    ap.add_argument("--time-limit", type=float, default=10.0, help="[s] per solve")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", default=None, help="append one JSON line per solve here")
    ap.add_argument("--report", default=None, help="print the tables of a saved --out file")
    ap.add_argument("--compare-heuristics", action="store_true",
                    help="exact BFS tables against landmark (ALT) bounds, with lacam")
    args = ap.parse_args(argv)
    if args.compare_heuristics:
        mapf.warm_up()
        maps = [m for m in args.maps if m in WAREHOUSES] or list(WAREHOUSES)
        agents = [100, 400, 1000] if args.agents == list(AGENTS) else args.agents
        print(compare_heuristics(maps, agents, args.time_limit, args.seed))
        return 0
    if args.report:
        rows = []
        for line in Path(args.report).read_text().splitlines():
            d = json.loads(line)
            rows.append(Row(**{k: v for k, v in d.items() if k != "ratio"}))
        print(report(rows, args.time_limit))
        return 0
    if args.quick:
        args.maps = [WAREHOUSES[0], SMALL_MAPS[0]]
        args.agents = [50, 100, 200]
        args.small_agents = [5, 10, 50]
        args.star_agents = [100]
        args.star_small_agents = [10]
        args.time_limit = min(args.time_limit, 2.0)
    print(f"compiling kernels: {mapf.warm_up():.1f} s", file=sys.stderr)
    tasks = plan_tasks(args)
    if args.quick:
        tasks = [t for t in tasks if not (t[0] in WAREHOUSES and t[1] != "random-1")]
    rows: list[Row] = []
    failed: set[tuple[str, str, str]] = set()
    sink = open(args.out, "a") if args.out else None
    try:
        for name, scen, n, solver in tqdm(tasks, desc="mapf", unit="solve"):
            if solver in STOP_AFTER_FAILURE and (name, scen, solver) in failed:
                continue
            row = run_one(name, scen, n, solver, args.time_limit, args.seed)
            rows.append(row)
            if not row.solved:
                failed.add((name, scen, solver))
            if sink:
                sink.write(json.dumps(asdict(row)) + "\n")
                sink.flush()
    finally:
        if sink:
            sink.close()
    print(report(rows, args.time_limit))
    return 1 if any(not r.valid for r in rows) else 0


if __name__ == "__main__":
    sys.exit(main())
