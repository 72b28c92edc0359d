"""Batch planning throughput: ``planners.plan_many`` against a loop of ``planners.plan``.

``python -m benchmarks.batch`` (``--quick``: fewer repeats). The thesis warehouse at
0.05 m (600 x 1000 cells), mlb_astar with default options, 100 and 1000 seeded random
pairs at least 30 m apart; both run in the same process, medians over repeats.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

import planners
import warehouses
from benchmarks._report import check, markdown
from benchmarks.planners import main_region, random_pairs
from planners import CostModel


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="1 repeat instead of 5")
    ap.add_argument("--threads", type=int, default=None, help="plan_many threads (cores)")
    args = ap.parse_args(argv)
    repeats = 1 if args.quick else 5
    cm = warehouses.generate("thesis").to_costmap(0.05, 5)
    model = CostModel.thesis()
    pairs = random_pairs(cm, model, 1000, 600.0, seed=0, main=main_region(cm, model))
    starts = np.array([s for s, _ in pairs])
    goals = np.array([g for _, g in pairs])
    planners.plan_many(cm, starts[:8], goals[:8], threads=args.threads)  # tables, JIT, pool
    for s, g in zip(starts[:8], goals[:8], strict=True):  # the shared workspace
        planners.plan(cm, s, g)
    rows, ratios = [], {}
    for n in (100, 1000):
        loop_t, batch_t = [], []
        for _ in range(repeats):
            t0 = time.perf_counter()
            ref = [planners.plan(cm, s, g) for s, g in zip(starts[:n], goals[:n], strict=True)]
            loop_t.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            got = planners.plan_many(cm, starts[:n], goals[:n], threads=args.threads)
            batch_t.append(time.perf_counter() - t0)
        same = all(a.cost == b.cost for a, b in zip(ref, got, strict=True))
        lq, bq = n / np.median(loop_t), n / np.median(batch_t)
        ratios[n] = bq / lq
        rows.append([str(n), f"{lq:,.0f}", f"{bq:,.0f}", f"{bq / lq:.2f}x",
                     "yes" if same else "NO"])
    print(f"## plan_many vs a loop of plan ({os.cpu_count()} cores, thesis warehouse)\n")
    print(markdown(["pairs", "loop queries/s", "plan_many queries/s", "ratio", "same costs"],
                   rows))
    print()
    for n, r in ratios.items():
        print(check(f"plan_many >= 1.7x the loop at {n} pairs", r >= 1.7, f"{r:.2f}x"))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
