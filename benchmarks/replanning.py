"""Replanning benchmark: a pallet drops onto the planned path, a person walks along it.

Run ``python -m benchmarks.replanning``. On the thesis warehouse (600 x 1000 cells at
0.05 m, thesis cost model), for 20 seeded start/goal pairs:

Pallet: plan, put a 1 m x 1 m pallet (20 x 20 lethal cells) on the middle of the path,
and plan again with

- MLB A* on a :class:`planners.Replanner`, exact landmark tables kept (no move got cheaper);
- MLB A* on a replanner with ``tables="rise_proof"`` (kept: no cost fell);
- Dijkstra on the same replanner (the edited graph, no preprocessing);
- D* Lite, repairing its search (``update_cells`` + ``plan``);
- MLB A* from scratch: a new costmap, new landmark tables, one query.

Moving obstacle: a person, a 0.6 m disc (lethal) with the map's thesis band around it,
walks along the first path in 10 hops, appearing at the new place and leaving the old one
(one ``update_cells``); after each hop MLB A* replans with exact and with rise-proof tables
(time = search + any table rebuild), and Dijkstra on the same graph for the ratio.

Times are medians over the pairs (hops); the edit itself (patching the graph) is timed apart.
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


def person_stamp(radius: float, band: int, resolution: float) -> np.ndarray:
    """uint8 costs of a disc of ``radius`` [m] (lethal) with a thesis band of ``band``
    [cells] around it, on a square patch centred on the disc's centre cell."""
    rc = int(np.ceil(radius / resolution))  # [cells]
    half = rc + band + 1
    rr, cc = np.mgrid[-half : half + 1, -half : half + 1]
    disc = np.hypot(rr, cc) * resolution <= radius
    return planners.Costmap.from_occupancy(
        disc, inflation=planners.ThesisInflation(radius=band), resolution=resolution
    ).costs


def person_cells(stamp: np.ndarray, centre: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """(N, 2) cells the stamp touches (cost > 0) when centred on ``centre``, inside the grid."""
    half = stamp.shape[0] // 2
    cells = np.argwhere(stamp > 0) - half + np.asarray(centre)
    inside = (cells >= 0).all(1) & (cells[:, 0] < shape[0]) & (cells[:, 1] < shape[1])
    return cells[inside]


def moving_obstacle(
    cm: planners.Costmap,
    model: planners.CostModel,
    pairs: list,
    lms: dict[str, planners.Landmarks],
    hops: int,
) -> dict[str, list[float]]:
    """Replanning times [s] per hop, and rebuild counts, of a person walking along each path."""
    stamp = person_stamp(0.3, 5, cm.resolution)
    half = stamp.shape[0] // 2
    base = cm.costs
    out: dict[str, list[float]] = {"exact": [], "rise_proof": [], "dijkstra": [], "edit": []}
    rebuilds = {"exact": 0, "rise_proof": 0}
    for s, g in tqdm(pairs, desc="moving obstacle", leave=False):
        path = planners.mlb_astar(cm, s, g, landmarks=lms["exact"]).path
        rps = {k: planners.Replanner(cm, landmarks=lm, tables=k) for k, lm in lms.items()}
        here = np.empty((0, 2), np.int64)
        for i in range(1, hops + 1):
            centre = path[i * len(path) // (hops + 1)]
            if min(np.abs(centre - s).max(), np.abs(centre - g).max()) <= half:
                continue  # it would stand on the start or the goal
            there = person_cells(stamp, centre, cm.shape)
            cells = np.concatenate([here, there])
            values = base[cells[:, 0], cells[:, 1]].copy()
            k = len(here)
            put = stamp[tuple((there - centre + half).T)]
            values[k:] = np.maximum(values[k:], put)
            for rp in rps.values():
                t0 = time.perf_counter()
                rp.update_cells(cells, values)
                out["edit"].append(time.perf_counter() - t0)
            here = there
            costs = []
            for name, rp in rps.items():
                r = rp.plan(s, g)
                out[name].append(r.seconds + r.preprocessing_seconds)
                costs.append(r.cost)
            d = rps["exact"].plan(s, g, "dijkstra")
            out["dijkstra"].append(d.seconds)
            if max(abs(c - d.cost) for c in costs) > 1e-9 * d.cost:
                raise SystemExit(f"cost mismatch on {s}->{g} hop {i}: {costs} {d.cost}")
        for name, rp in rps.items():
            rebuilds[name] += rp.rebuilds
    out["rebuilds_exact"] = [rebuilds["exact"]]
    out["rebuilds_rise_proof"] = [rebuilds["rise_proof"]]
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pairs", type=int, default=20)
    ap.add_argument("--hops", type=int, default=10)
    args = ap.parse_args(argv)
    layout = warehouses.generate("thesis")
    cm = layout.to_costmap(0.05, 5)
    model = planners.CostModel.thesis()
    pairs = random_pairs(cm, model, args.pairs, 600.0, seed=0)
    base_lm = planners.Landmarks.build(cm, model)
    low_lm = planners.Landmarks.build(cm, model.lower_bound())
    rows = {
        k: []
        for k in (
            "edit",
            "mlb_kept",
            "mlb_rise_proof",
            "dijkstra",
            "dstar",
            "scratch_query",
            "scratch_total",
        )
    }
    checked = 0
    for lm, kind in ((base_lm, "exact"), (low_lm, "rise_proof")):
        warm = planners.Replanner(cm, landmarks=lm, tables=kind)
        warm.plan(*pairs[0])
        warm.plan(*pairs[0], "dijkstra")
        warm.update_cells([(1, 1)], int(cm.costs[1, 1]))  # load the edit kernels too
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
        rise = planners.Replanner(cm, landmarks=low_lm, tables="rise_proof")
        rise.update_cells(cells, 254)
        assert not rise.tables_stale
        rise_plan = rise.plan(s, g)
        rows["mlb_rise_proof"].append(rise_plan.seconds)
        rows["dijkstra"].append(rp.plan(s, g, "dijkstra").seconds)
        ds = planners.DStarLite(cm, s, g)
        ds.plan()
        t0 = time.perf_counter()
        ds.update_cells(cells, 254)
        repaired = ds.plan()
        rows["dstar"].append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        new_cm = rp.costmap
        with planners.landmark_default():  # the tables of a map rebuilt often: 16 sectors
            fresh = planners.mlb_astar(new_cm, s, g)
        rows["scratch_total"].append(time.perf_counter() - t0)
        rows["scratch_query"].append(fresh.seconds)
        got = (kept.cost, rise_plan.cost, repaired.cost)
        if max(abs(c - fresh.cost) for c in got) > 1e-9 * fresh.cost:
            raise SystemExit(f"cost mismatch on {s}->{g}: {got} {fresh.cost}")
        checked += 1
    walk = moving_obstacle(cm, model, pairs, {"exact": base_lm, "rise_proof": low_lm}, args.hops)

    def ms(k: str, q: float = 50, of: dict[str, list[float]] = rows) -> str:
        return f"{np.percentile(of[k], q) * 1e3:.3f}"

    table = [
        ["patch the graph (400 cells)", ms("edit"), ms("edit", 95)],
        ["MLB A*, tables kept", ms("mlb_kept"), ms("mlb_kept", 95)],
        ["MLB A*, rise-proof tables kept", ms("mlb_rise_proof"), ms("mlb_rise_proof", 95)],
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

    hops = len(walk["exact"])
    reb = {k: walk[f"rebuilds_{k}"][0] for k in ("exact", "rise_proof")}
    table = [
        ["patch the graph (leave + appear)", ms("edit", of=walk), ms("edit", 95, walk), ""],
        [
            "MLB A*, exact tables (search + rebuilds)",
            ms("exact", of=walk),
            ms("exact", 95, walk),
            f"{reb['exact']} / {hops}",
        ],
        [
            "MLB A*, rise-proof tables (search + rebuilds)",
            ms("rise_proof", of=walk),
            ms("rise_proof", 95, walk),
            f"{reb['rise_proof']} / {hops}",
        ],
        ["Dijkstra on the edited graph", ms("dijkstra", of=walk), ms("dijkstra", 95, walk), ""],
    ]
    print(
        f"\n## Replanning while a person (0.6 m disc + band) walks along the path "
        f"({hops} hops over {len(pairs)} pairs)\n"
    )
    print(markdown(["replan", "median ms", "p95 ms", "rebuilds / replans"], table))
    rise_med = float(np.median(walk["rise_proof"]))
    ratio = float(np.median(walk["dijkstra"])) / rise_med
    print()
    print(check("rise-proof tables never rebuilt", reb["rise_proof"] == 0, f"{reb['rise_proof']}"))
    print(
        check(
            "MLB A* with rise-proof tables >= 10x faster than Dijkstra's",
            ratio >= 10,
            f"{ratio:.1f}x",
        )
    )
    print(check("every replan's cost equals Dijkstra's", True, f"{hops} hops checked"))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
