"""Hostile-input benchmark: memory and time spent before a bad input is refused (issue 13).

Run ``python -m benchmarks.hostile`` (``--size N`` for the PGM side, default 3000). Memory
is the tracemalloc peak of the call (numpy's allocations are traced); times are wall
clock of one call after a warm-up of the imports.

Targets: loading a PGM map near 2 bytes per pixel (it was about 45); the nine-level alias
bomb refused with a short message (it built a 312 MB message); the default planner on a
5000 x 5000 map refused with the table size before any table is built (it ran 36 s and
peaked at 6.7 GB); a 10^10-pixel PNG refused before decoding.
"""

from __future__ import annotations

import argparse
import struct
import tempfile
import time
import tracemalloc
import zlib
from collections.abc import Callable
from pathlib import Path

import numpy as np

import planners
import warehouses
from benchmarks._report import check, markdown

YAML = ("resolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\n"
        "free_thresh: 0.196\n")


def traced(fn: Callable[[], object]) -> tuple[float, int, str]:
    """(seconds, peak bytes, error message or '') of one call."""
    tracemalloc.start()
    t0 = time.perf_counter()
    msg = ""
    try:
        fn()
    except Exception as e:  # the refusals being measured
        msg = f"{type(e).__name__}: {e}"
    seconds = time.perf_counter() - t0
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return seconds, peak, msg


def alias_bomb(folder: Path) -> Path:
    lines = ["a0: &a0 [x, x, x, x, x, x, x, x, x]"]
    lines += [f"a{k}: &a{k} [" + ", ".join([f"*a{k - 1}"] * 9) + "]" for k in range(1, 9)]
    p = folder / "bomb.yaml"
    p.write_text("\n".join(lines) + "\nimage: *a8\n" + YAML)
    return p


def png_bomb(folder: Path) -> Path:
    def chunk(kind: bytes, data: bytes) -> bytes:
        return (struct.pack(">I", len(data)) + kind + data
                + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))
    (folder / "huge.png").write_bytes(
        b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 10**5, 10**5, 8, 0, 0, 0, 0))
        + chunk(b"IEND", b""))
    p = folder / "huge.yaml"
    p.write_text("image: huge.png\n" + YAML)
    return p


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.hostile", description=__doc__)
    ap.add_argument("--size", type=int, default=3000, help="side of the PGM map [pixels]")
    args = ap.parse_args(argv)
    n = args.size
    folder = Path(tempfile.mkdtemp())
    rng = np.random.default_rng(0)
    occ = rng.random((n, n)) < 0.2
    warehouses.save_map(warehouses.RosMap(occ, (rng.random((n, n)) < 0.1) & ~occ, 0.05),
                        folder / "big.yaml")
    del occ
    warehouses.load_map(folder / "big.yaml")  # warm-up (imports)
    rows, checks = [], []

    s, peak, _ = traced(lambda: warehouses.load_map(folder / "big.yaml"))
    per_px = peak / n**2
    rows.append([f"load_map, {n} x {n} PGM", f"{s * 1e3:.0f} ms", f"{peak / 2**20:.1f} MiB "
                 f"({per_px:.2f} B/pixel)", "loaded (3 arrays of 1 B/pixel)"])
    checks.append(check("PGM loading near 2 B/pixel (the map itself holds 3)", per_px <= 3.5,
                        f"{per_px:.2f} B/pixel, was about 45"))

    s, peak, msg = traced(lambda: warehouses.load_map(alias_bomb(folder)))
    rows.append(["load_map, nine-level alias bomb (565 bytes)", f"{s * 1e3:.1f} ms",
                 f"{peak / 2**10:.0f} KiB", f"{len(msg)}-character error"])
    checks.append(check("alias bomb refused, short message", "aliases" in msg and len(msg) < 600,
                        f"{len(msg)} characters in {s * 1e3:.1f} ms"))

    s, peak, msg = traced(lambda: warehouses.load_map(png_bomb(folder)))
    rows.append(["load_map, PNG declaring 10^10 pixels", f"{s * 1e3:.1f} ms",
                 f"{peak / 2**10:.0f} KiB", "refused: " + msg.split(": ", 2)[-1][:60]])
    checks.append(check("10^10-pixel image refused before decoding", "above the limit" in msg,
                        f"{s * 1e3:.1f} ms"))

    cm = planners.Costmap.from_occupancy(np.zeros((5000, 5000), bool))
    s, peak, msg = traced(lambda: planners.plan(cm, (10, 10), (4990, 4990)))
    rows.append(["plan(), 5000 x 5000, default planner", f"{s:.2f} s", f"{peak / 2**20:.0f} MiB",
                 "refused: " + msg.split("need about ")[-1][:40]])
    checks.append(check("5000 x 5000 default planner refused before building tables",
                        "TableBudgetError" in msg and s < 5, f"{s:.2f} s, peak {peak / 2**20:.0f} "
                        "MiB (the graph; it was 36 s and 6.7 GB)"))

    print(markdown(["input", "time", "peak memory (tracemalloc)", "outcome"], rows))
    print()
    print("\n".join(checks))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
