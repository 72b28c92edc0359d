"""``mlb-nav demo`` (and ``make demo``): the planner comparison on the thesis warehouse,
quick settings, then one scripted episode of ``MLBWarehouse-v0`` and one of
``MLBWarehouseDynamic-v0`` (moving agents, unknown pallets, replanning).

Writes ``<out>/planners.png`` (every planner's path over the warehouse, the thesis's
figure, on Test 1), ``<out>/episode.gif``, ``<out>/dynamic.gif``, ``<out>/fleet.gif``
(two minutes of a 12-robot fleet under ``"mapf"`` coordination) and ``<out>/demo.md`` (the
table).
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from pathlib import Path
from typing import Any

__all__ = ["DemoResult", "run_demo"]

#: The reset seed of the demo's dynamic episode (10 agents, pallets found on the way).
DYNAMIC_SEED = 3
#: The demo's fleet episode (out/fleet.gif): robots and simulated minutes.
FLEET_ROBOTS = 12
FLEET_MINUTES = 2.0  # the first tasks end after about a minute


@dataclass(frozen=True)
class DemoResult:
    """The bench report and episode of the demo, and the files it wrote."""

    report: Any
    episode: Any
    table: str
    planners_png: Path
    episode_gif: Path
    table_md: Path
    dynamic: Any = None
    dynamic_gif: Path | None = None
    fleet: Any = None
    fleet_gif: Path | None = None


def run_demo(out: str | Path = "out", *, repeats: int = 3, layout: str = "thesis",
             progress: bool = False) -> DemoResult:
    """Run the demo and write its files under ``out``.

    Examples
    --------
    >>> r = run_demo("out")  # doctest: +SKIP
    >>> r.planners_png.name, r.episode.success  # doctest: +SKIP
    ('planners.png', True)
    """
    from planners.pictures import save_png

    from ._common import DYNAMIC_ENV_ID, out_dir
    from .bench import bench, bench_queries, markdown_report, overlay
    from .record import record_episode

    folder = out_dir(out)
    queries = bench_queries([layout])
    report = bench(queries, repeats=repeats, progress=progress)
    table = markdown_report(report)
    first = report.queries[0]
    png = save_png(overlay(first, report.rows_of(first)), folder / "planners.png")
    md = folder / "demo.md"
    md.write_text(table + "\n")
    gif, ep = record_episode(folder / "episode.gif", layout=layout, query=first.name)
    dyn_gif, dyn = record_episode(folder / "dynamic.gif", layout=layout, query=None,
                                  seed=DYNAMIC_SEED, frame_every=3, env_id=DYNAMIC_ENV_ID,
                                  env_kwargs={"map_knowledge": "partial"})
    from .fleet import run_fleet

    fleet = run_fleet(folder, robots=FLEET_ROBOTS, minutes=FLEET_MINUTES, coordination="mapf",
                      layout=layout)
    return DemoResult(report, ep, table, png, gif, md, dyn, dyn_gif, fleet.episode, fleet.gif)


# -- mlb-nav demo --------------------------------------------------------------------------


def _add_demo(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "demo", help="the planner comparison on the thesis warehouse and one scripted episode",
        description=("Run the planner comparison on the thesis warehouse's Tests 1-3 (quick "
                     "settings) and one scripted episode of MLBWarehouse-v0 on Test 1; print "
                     "the table and write planners.png, episode.gif and demo.md under --out."))
    from ._common import int_arg

    p.add_argument("--repeats", type=int_arg(1, 1000), default=3,
                   help="repeats per query (default 3)")
    p.add_argument("--out", default="out")
    p.set_defaults(func=_cmd_demo)


def _cmd_demo(args: argparse.Namespace) -> int:
    from ._common import prepare_out
    from .record import outcome

    prepare_out(args.out)
    r = run_demo(args.out, repeats=args.repeats, progress=True)
    print(r.table)
    ep = r.episode
    print(f"\nscripted episode on {ep.layout}: {outcome(ep)} after {ep.steps} steps, "
          f"reference path {ep.path_length:.1f} m ({ep.planner}, planned in "
          f"{ep.planning_time * 1e3:.2f} ms)")
    d = r.dynamic
    print(f"dynamic episode (10 agents, partial map, replanning): {outcome(d)} after "
          f"{d.steps} steps")
    f = r.fleet
    print(f"fleet episode ({f.robots} robots, mapf, {f.seconds / 60:.0f} min): {f.tasks} "
          f"tasks, {f.robot_pairs} robot-robot contacts, {f.deadlocks} deadlocks")
    for path in (r.table_md, r.planners_png, r.episode_gif, r.dynamic_gif, r.fleet_gif):
        print(f"wrote {path}")
    return 0
