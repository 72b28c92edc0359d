"""Replanning benchmark: a pallet drops onto the planned path, the robot plans again.

Run ``python -m benchmarks.replanning``. On the thesis warehouse (600 x 1000 cells at
0.05 m, thesis cost model), for 20 seeded start/goal pairs: plan, put a 1 m x 1 m pallet
(20 x 20 lethal cells) on the middle of the path, and plan again with

- MLB A* on a :class:`planners.Replanner`, landmark tables kept (no move got cheaper);
- Dijkstra on the same replanner (the edited graph, no preprocessing);
- D* Lite, repairing its search (``update_cells`` + ``plan``);
- MLB A* from scratch: a new costmap, new landmark tables, one query.

Times are medians over the pairs; the edit itself (patching the graph) is timed apart.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from tqdm import tqdm

import planners
import warehouses
from benchmarks._report import check, markdown
from benchmarks.planners import random_pairs


def pallet_cells(path: np.ndarray, shape: tuple[int, int], half: int = 10) -> np.ndarray:
    """The cells of a (2 half) x (2 half) square centred on the middle of ``path``."""
    r, c = path[len(path) // 2]
    rows = np.arange(max(r - half, 1), min(r + half, shape[0] - 1))
    cols = np.arange(max(c - half, 1), min(c + half, shape[1] - 1))
    rr, cc = np.meshgrid(rows, cols, indexing="ij")
    return np.stack([rr.ravel(), cc.ravel()], axis=1)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pairs", type=int, default=20)
    args = ap.parse_args(argv)
    layout = warehouses.generate("thesis")
    cm = layout.to_costmap(0.05, 5)
    model = planners.CostModel.thesis()
    pairs = random_pairs(cm, model, args.pairs, 600.0, seed=0)
    base_lm = planners.Landmarks.build(cm, model)
    rows = {
        k: [] for k in ("edit", "mlb_kept", "dijkstra", "dstar", "scratch_query", "scratch_total")
    }
    checked = 0
    warm = planners.Replanner(cm, landmarks=base_lm)
    warm.plan(*pairs[0])
    warm.plan(*pairs[0], "dijkstra")
    warm.update_cells([(1, 1)], int(cm.costs[1, 1]))  # load the edit kernel too
    d = planners.DStarLite(cm, *pairs[0])
    d.plan()
    for s, g in tqdm(pairs, desc="replanning", leave=False):
        first = planners.mlb_astar(cm, s, g, landmarks=base_lm)
        cells = pallet_cells(first.path, cm.shape)
        keep = ~((cells == s).all(1) | (cells == g).all(1))
        cells = cells[keep]
        rp = planners.Replanner(cm, landmarks=base_lm)
        rp.plan(s, g)
        t0 = time.perf_counter()
        rp.update_cells(cells, 254)
        rows["edit"].append(time.perf_counter() - t0)
        assert not rp.tables_stale
        try:
            kept = rp.plan(s, g)
        except planners.NoPathError:
            continue
        rows["mlb_kept"].append(kept.seconds)
        rows["dijkstra"].append(rp.plan(s, g, "dijkstra").seconds)
        ds = planners.DStarLite(cm, s, g)
        ds.plan()
        t0 = time.perf_counter()
        ds.update_cells(cells, 254)
        repaired = ds.plan()
        rows["dstar"].append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        new_cm = rp.costmap
        fresh = planners.mlb_astar(new_cm, s, g)
        rows["scratch_total"].append(time.perf_counter() - t0)
        rows["scratch_query"].append(fresh.seconds)
        if abs(kept.cost - fresh.cost) > 1e-9 * fresh.cost or abs(repaired.cost - fresh.cost) > (
            1e-9 * fresh.cost
        ):
            raise SystemExit(f"cost mismatch on {s}->{g}: {kept.cost} {repaired.cost} {fresh.cost}")
        checked += 1

    def ms(k: str, q: float = 50) -> str:
        return f"{np.percentile(rows[k], q) * 1e3:.3f}"

    table = [
        ["patch the graph (400 cells)", ms("edit"), ms("edit", 95)],
        ["MLB A*, tables kept", ms("mlb_kept"), ms("mlb_kept", 95)],
        ["Dijkstra on the edited graph", ms("dijkstra"), ms("dijkstra", 95)],
        ["D* Lite repair (update + plan)", ms("dstar"), ms("dstar", 95)],
        ["MLB A* from scratch: query only", ms("scratch_query"), ms("scratch_query", 95)],
        [
            "MLB A* from scratch: costmap + tables + query",
            ms("scratch_total"),
            ms("scratch_total", 95),
        ],
    ]
    print(f"## Replanning after a pallet lands on the path ({checked} pairs, 600 x 1000)\n")
    print(markdown(["replan", "median ms", "p95 ms"], table))
    med = float(np.median(rows["mlb_kept"]))
    ratio = float(np.median(rows["dijkstra"])) / med
    print()
    print(
        check("MLB A* replanning median <= 2 ms (tables kept)", med <= 2e-3, f"{med * 1e3:.3f} ms")
    )
    print(check("MLB A* replanning >= 10x faster than Dijkstra's", ratio >= 10, f"{ratio:.0f}x"))
    print(check("every replan's cost equals a fresh plan's", True, f"{checked} pairs checked"))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
