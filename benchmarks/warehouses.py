"""Warehouse benchmark: generating, rasterising and building costmaps; sampling; map I/O.

Run ``python -m benchmarks.warehouses`` (full) or ``--quick``. Every time is a median over
repeats (the machine may be shared); the 1000-layout sweep is timed end to end (generate,
rasterise, costmap) and repeated ``--sweeps`` times, reporting the median sweep.

Targets (issue 3, section 5): the thesis layout generated, rasterised and turned into a
costmap at 0.05 m in <= 50 ms; 1000 random layouts at 0.1 m in < 20 s. And for the env's
resets: ``sample_start_goal`` well under 1 ms after its first call on a costmap.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
from tqdm import tqdm

import warehouses
from benchmarks._report import check, markdown


def median_time(fn: Callable[[], object], repeats: int) -> tuple[float, float]:
    """(median, min) wall time [s] of ``fn()`` over ``repeats`` calls after one warm-up."""
    fn()
    ts = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t0)
    return float(np.median(ts)), float(np.min(ts))


def fmt_ms(s: float) -> str:
    return f"{s * 1e3:.2f}"


def layout_rows(repeats: int) -> tuple[list[list[str]], float]:
    rows, thesis_total = [], float("nan")
    cases = [("thesis", 0.05, 0.0), ("thesis", 0.05, 0.3), ("thesis", 0.1, 0.0),
             ("open", 0.05, 0.0), ("corridors", 0.05, 0.0), ("random", 0.05, 0.0),
             ("random", 0.1, 0.0)]
    for name, res, inscribed in tqdm(cases, desc="layouts", leave=False):
        lay = warehouses.generate(name, seed=0)
        gen = median_time(lambda n=name: warehouses.generate(n, seed=0), repeats)[0]
        ras = median_time(lambda lay=lay, r=res: lay.to_occupancy(r), repeats)[0]
        cmt = median_time(lambda lay=lay, r=res, i=inscribed: lay.to_costmap(r, 5, i), repeats)[0]
        total = median_time(
            lambda n=name, r=res, i=inscribed: warehouses.generate(n, seed=0).to_costmap(r, 5, i),
            repeats,
        )
        shape = lay.grid_shape(res)
        rows.append([name, f"{res:g}", f"{inscribed:g}", f"{shape[0]} x {shape[1]}",
                     str(len(lay.shelves)), fmt_ms(gen), fmt_ms(ras), fmt_ms(cmt),
                     f"{fmt_ms(total[0])} (min {fmt_ms(total[1])})"])
        if (name, res, inscribed) == ("thesis", 0.05, 0.0):
            thesis_total = total[0]
    return rows, thesis_total


def random_sweep(n: int, res: float, sweeps: int) -> tuple[float, list[float]]:
    """Median wall time [s] of generating + costmapping ``n`` random layouts, and all sweeps."""
    times = []
    for k in range(sweeps):
        t0 = time.perf_counter()
        for seed in tqdm(range(n), desc=f"random sweep {k + 1}/{sweeps}", leave=False):
            warehouses.generate("random", seed=seed).to_costmap(res)
        times.append(time.perf_counter() - t0)
    return float(np.median(times)), times


def sampling_rows(repeats: int) -> tuple[list[list[str]], float]:
    rows, typical = [], float("nan")
    for name, res in (("thesis", 0.05), ("random", 0.1)):
        lay = warehouses.generate(name, seed=0)
        for dmin in (5.0, 20.0, 40.0):
            firsts = []
            for _ in range(5):  # a fresh costmap each time: the cache build
                cm = lay.to_costmap(res, 5, 0.3)
                t0 = time.perf_counter()
                warehouses.sample_start_goal(cm, np.random.default_rng(0), dmin)
                firsts.append(time.perf_counter() - t0)
            rng = np.random.default_rng(1)
            ts = []
            for _ in range(repeats * 50):
                t0 = time.perf_counter()
                warehouses.sample_start_goal(cm, rng, dmin)
                ts.append(time.perf_counter() - t0)
            med = float(np.median(ts))
            rows.append([name, f"{res:g}", f"{dmin:g}", fmt_ms(float(np.median(firsts))),
                         f"{med * 1e6:.1f}", f"{np.percentile(ts, 99) * 1e6:.1f}"])
            if (name, dmin) == ("thesis", 5.0):
                typical = med
    return rows, typical


def io_rows(repeats: int) -> list[list[str]]:
    lay = warehouses.generate("thesis")
    occ = lay.to_occupancy(0.05)
    rows = []
    with tempfile.TemporaryDirectory() as d:
        p = Path(d) / "thesis.yaml"
        for fmt in ("pgm", "png"):
            save = median_time(lambda f=fmt: warehouses.save_map(occ, p, image_format=f), repeats)
            load = median_time(lambda: warehouses.load_map(p), repeats)
            rows.append([f"600 x 1000 {fmt}", fmt_ms(save[0]), fmt_ms(load[0])])
        prev = median_time(lambda: warehouses.render(lay), max(3, repeats // 3))
        rows.append(["preview render 600 x 1000", fmt_ms(prev[0]), "-"])
    return rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repeats, a 200-layout sweep")
    ap.add_argument("--repeats", type=int, default=None, help="repeats per timing (default 21)")
    ap.add_argument("--sweeps", type=int, default=None, help="1000-layout sweeps (default 3)")
    args = ap.parse_args(argv)
    repeats = args.repeats or (5 if args.quick else 21)
    sweeps = args.sweeps or (1 if args.quick else 3)
    n_random = 200 if args.quick else 1000

    lay_rows, thesis_total = layout_rows(repeats)
    sweep, all_sweeps = random_sweep(n_random, 0.1, sweeps)
    per_1000 = sweep * 1000 / n_random
    samp_rows, typical = sampling_rows(max(3, repeats // 3))
    file_rows = io_rows(max(3, repeats // 3))

    print("## Layouts: generate, rasterise, costmap (median ms; inflation radius 5 cells)\n")
    print(markdown(["layout", "res [m]", "inscribed [m]", "grid", "shelves", "generate",
                    "rasterise", "to_costmap", "generate + costmap"], lay_rows))
    print(f"\n## {n_random} random layouts at 0.1 m, generate + rasterise + costmap\n")
    print(markdown(["sweeps", "median sweep [s]", "per layout [ms]", "all sweeps [s]"],
                   [[str(sweeps), f"{sweep:.2f}", f"{sweep / n_random * 1e3:.2f}",
                     ", ".join(f"{t:.2f}" for t in all_sweeps)]]))
    print("\n## sample_start_goal (inscribed radius 0.3 m)\n")
    print(markdown(["layout", "res [m]", "min distance [m]", "first call [ms]",
                    "median after [us]", "p99 after [us]"], samp_rows))
    print("\n## Map files (median ms)\n")
    print(markdown(["what", "save / render", "load"], file_rows))
    print("\n## Targets\n")
    print(check("thesis generate + rasterise + costmap at 0.05 m <= 50 ms", thesis_total <= 0.05,
                f"{thesis_total * 1e3:.1f} ms"))
    label = "1000 random layouts at 0.1 m < 20 s"
    detail = f"{per_1000:.2f} s" + ("" if n_random == 1000 else f" (from {n_random} layouts)")
    print(check(label, per_1000 < 20.0, detail))
    print(check("sample_start_goal after the first call < 1 ms (median)", typical < 1e-3,
                f"{typical * 1e6:.0f} us"))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
