"""Responsiveness of the planner viewer (``mlb-nav view``) on the thesis warehouse.

Run ``python -m benchmarks.viewer`` (``--repeats N``, ``--layout``, ``--resolution``).
Prints a markdown table: for each interaction, the wall time [ms] of handling the event
and redrawing the frame into the window (numpy frame, text, display under SDL's dummy
driver), median and worst over the repeats. Planning and the costmap/landmark rebuild are
timed apart (they are not redraws); the target (issue 6) is every redraw < 50 ms at
600 x 1000 cells.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time
from collections.abc import Callable

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")

from benchmarks._report import check, markdown
from mlb_nav_env.viewer import (
    ClickCell,
    KeyPress,
    MapSource,
    Plan,
    PointerDown,
    PointerMove,
    PointerUp,
    Viewer,
    ViewerApp,
)

TARGET_MS = 50.0


def timed(fn: Callable[[], object], repeats: int, setup: Callable[[], object] | None = None
          ) -> list[float]:
    """Wall times [ms] of ``fn()`` over ``repeats`` calls (``setup()`` untimed before each)."""
    out = []
    for _ in range(repeats):
        if setup is not None:
            setup()
        t0 = time.perf_counter()
        fn()
        out.append((time.perf_counter() - t0) * 1e3)
    return out


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--layout", default="thesis")
    p.add_argument("--resolution", type=float, default=0.05, help="[m/cell]")
    p.add_argument("--repeats", type=int, default=30)
    args = p.parse_args(argv)

    source = MapSource.from_layout(args.layout, resolution=args.resolution)
    t0 = time.perf_counter()
    viewer = Viewer(source)
    viewer.finish()
    build_s = time.perf_counter() - t0
    app = ViewerApp(viewer, visible=True)
    lay = viewer.layout
    h, w = source.shape
    app.redraw()  # warm-up: both map pictures, fonts
    app.feed(KeyPress("v"))
    app.redraw()
    app.feed(KeyPress("v"))
    app.redraw()

    def step(*events) -> Callable[[], None]:
        def run() -> None:
            for e in events:
                app.feed(e)
            app.redraw()
        return run

    start, goal = (40, 40), (h - 60, w - 50)
    sx, sy = lay.pixel_of(start)
    gx, gy = lay.pixel_of(goal)
    sl = lay.slider
    row = lay.planner_row(1)
    rows: list[tuple[str, list[float]]] = []
    moves = iter(range(10**6))
    rows.append(("hover over the map", timed(
        lambda: step(PointerMove(sx + next(moves) % 300, sy - 5))(), args.repeats)))
    rows.append(("click the start", timed(step(PointerDown(sx, sy), PointerUp(sx, sy)),
                                          args.repeats, lambda: app.feed(KeyPress("c")))))
    rows.append(("click the goal", timed(step(PointerDown(gx, gy), PointerUp(gx, gy)),
                                         args.repeats, lambda: (app.feed(KeyPress("c")),
                                                                app.feed(ClickCell(*start))))))
    wall = (0, 0)
    rows.append(("refused click (wall)", timed(step(ClickCell(*wall)), args.repeats)))
    rows.append(("tick box", timed(step(PointerDown(row.x + 4, row.y + 4)), args.repeats)))
    rows.append(("map / costmap view", timed(step(KeyPress("v")), args.repeats)))
    y = sl.y + sl.h // 2
    app.feed(PointerDown(lay.slider_x(5), y))
    drag = iter(range(10**6))
    rows.append(("drag the slider", timed(
        lambda: step(PointerMove(lay.slider_x(next(drag) % 21), y, True))(), args.repeats)))
    app.feed(PointerMove(lay.slider_x(5), y, True))
    app.feed(PointerUp(lay.slider_x(5), y))  # back to 5: no rebuild
    app.feed(KeyPress("c"))
    app.feed(ClickCell(*start))
    app.feed(ClickCell(*goal))
    plan_ms = timed(lambda: app.feed(Plan()), 3)
    rows.append(("redraw with new paths", timed(app.redraw, args.repeats,
                                                lambda: app.feed(Plan()))))
    rows.append(("redraw, paths drawn", timed(app.redraw, args.repeats)))
    rows.append(("screenshot frame (no PNG)", timed(app.frame, args.repeats)))
    app.feed(KeyPress("l"))
    rows.append(("type a map path", timed(step(KeyPress("a", "a")), args.repeats)))
    app.feed(KeyPress("escape"))
    rebuild_ms = timed(lambda: (app.feed(KeyPress("]")), app.feed(KeyPress("["))), 2)
    app.close()

    table = [[what, f"{statistics.median(ts):.1f}", f"{max(ts):.1f}"] for what, ts in rows]
    worst = max(statistics.median(ts) for _, ts in rows)
    print(f"# Viewer redraws: {args.layout} at {args.resolution:g} m/cell, {h} x {w} cells, "
          f"window {lay.size[0]} x {lay.size[1]} px, {args.repeats} repeats\n")
    print(markdown(["interaction (event + redraw)", "median ms", "worst ms"], table))
    print()
    print(markdown(["not a redraw", "ms"], [
        ["start-up: costmap + landmark tables (MLB A* and thesis variant)",
         f"{build_s * 1e3:.0f}"],
        ["plan with all five planners (median of 3)", f"{statistics.median(plan_ms):.0f}"],
        ["inflation +1 then -1: two costmap + landmark rebuilds",
         f"{statistics.median(rebuild_ms):.0f}"],
    ]))
    print()
    print(check(f"every redraw < {TARGET_MS:g} ms (median)", worst < TARGET_MS,
                f"slowest median {worst:.1f} ms"))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
