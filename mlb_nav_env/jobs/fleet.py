"""``mlb-nav fleet``: one fleet episode with the scripted controller: a table and a GIF.

``mlb-nav fleet --robots N --minutes M --coordination C --seed S --out DIR`` runs the
fleet env (:mod:`mlb_nav_env.fleet`) for M simulated minutes, prints the episode's
figures and writes ``DIR/fleet.gif``. ``--policy FILE`` drives the robots with a learned
fleet policy (:class:`mlb_nav_env.fleet.imitation.FleetPolicy`) instead; with
``--episodes K`` it runs the scripted controller and the policy on the same seeds
``S .. S+K-1`` and prints their totals side by side (no GIF).
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ._common import float_arg, headless, int_arg, markdown, prepare_out

__all__ = ["FleetJob", "fleet_table", "run_fleet"]

MAX_FRAMES = 150


@dataclass(frozen=True)
class FleetJob:
    """What :func:`run_fleet` produced."""

    episode: Any
    table: str
    gif: Path | None


def fleet_table(rows: list[tuple[str, Any]]) -> str:
    """The markdown table of ``(label, FleetEpisode)`` rows."""
    head = ["run", "robots", "minutes", "tasks", "tasks / robot-h", "robot-robot",
            "robot-shelf", "robot-agent", "deadlocks", "plan ms median", "plan ms p95",
            "robot-steps / s"]
    body = [[label, str(e.robots), f"{e.seconds / 60:.1f}", str(e.tasks),
             f"{e.tasks_per_robot_hour:.1f}", str(e.robot_pairs), str(e.collisions_shelf),
             str(e.collisions_agent), str(e.deadlocks), f"{e.planning_ms[0]:.2f}",
             f"{e.planning_ms[1]:.2f}", f"{e.robot_steps_per_second:,.0f}"]
            for label, e in rows]
    return markdown(head, body)


def run_fleet(out: str | Path = "out", *, robots: int = 10, minutes: float = 2.0,
              coordination: str = "mapf", seed: int = 0, layout: str = "thesis",
              dynamic_obstacles: int = 0, gif: bool = True, gif_name: str = "fleet.gif",
              render_size: tuple[int, int] = (750, 450), policy: str | Path | None = None
              ) -> FleetJob:
    """Run one episode and write ``out/<gif_name>`` (at most 150 frames); ``policy``: a
    learned fleet policy's file drives the robots instead of the scripted controller.

    Examples
    --------
    >>> job = run_fleet("out", robots=4, minutes=0.5)  # doctest: +SKIP
    """
    from ..episodes import save_frames
    from ..fleet import parallel_env
    from ..fleet.episodes import run_fleet_episode

    headless()
    folder = prepare_out(out)
    env = parallel_env(render_mode="rgb_array" if gif else None, robots=robots,
                       coordination=coordination, time_limit=minutes * 60.0, layout=layout,
                       dynamic_obstacles=dynamic_obstacles, render_size=render_size)
    every = max(1, -(-env.config.steps // MAX_FRAMES)) if gif else None
    ctrl = None
    if policy is not None:
        from ..fleet.imitation import FleetPolicy

        ctrl = FleetPolicy.load(policy)
    ep = run_fleet_episode(env, seed, frame_every=every, controller=ctrl)
    path = (save_frames(ep.frames, folder / gif_name, fps=env.metadata["render_fps"] / every)
            if gif and ep.frames else None)
    label = f"{layout} {coordination} seed {seed}" + (" policy" if policy is not None else "")
    table = fleet_table([(label, ep)])
    return FleetJob(ep, table, path)


def _add_fleet(sub: argparse._SubParsersAction) -> None:
    from ..fleet.config import COORDINATIONS

    p = sub.add_parser(
        "fleet", help="a fleet of robots with lifelong pick-and-deliver tasks: table and GIF",
        description=("Run the fleet env with the scripted controller for --minutes "
                     "simulated minutes; print tasks, collisions, deadlocks, planning time "
                     "and speed; write fleet.gif under --out."))
    p.add_argument("--robots", type=int_arg(1, 200), default=10, help="fleet size (default 10)")
    p.add_argument("--minutes", type=float_arg(0.0, strict=True), default=2.0,
                   help="simulated minutes (default 2)")
    p.add_argument("--coordination", choices=sorted(COORDINATIONS), default="mapf",
                   help="none, reactive or mapf (default mapf)")
    p.add_argument("--seed", type=int_arg(0), default=0, help="episode seed (default 0)")
    p.add_argument("--layout", default="thesis", help="layout name (default thesis)")
    p.add_argument("--people", type=int_arg(0, 100), default=0,
                   help="moving people and forklifts (default 0)")
    p.add_argument("--no-gif", action="store_true", help="skip the GIF")
    p.add_argument("--out", default="out/fleet", help="output directory (default out/fleet)")
    p.add_argument("--policy", default=None,
                   help="a learned fleet policy (.zip) drives the robots instead of the "
                        "scripted controller")
    p.add_argument("--episodes", type=int_arg(1, 1000), default=1,
                   help="with --policy and more than 1: the scripted controller and the "
                        "policy on seeds --seed .. --seed+K-1, totals side by side")
    p.set_defaults(func=_cmd_fleet)


def _cmd_fleet(args: argparse.Namespace) -> int:
    if args.policy is not None and args.episodes > 1:
        from ..fleet.imitation import FleetPolicy, compare, comparison_table

        pol = FleetPolicy.load(args.policy)  # a ValueError says what is wrong
        headless()
        rows = compare(pol, range(args.seed, args.seed + args.episodes), robots=args.robots,
                       minutes=args.minutes, coordination=args.coordination,
                       layout=args.layout, dynamic_obstacles=args.people)
        print(comparison_table(rows))
        return 0
    job = run_fleet(args.out, robots=args.robots, minutes=args.minutes,
                    coordination=args.coordination, seed=args.seed, layout=args.layout,
                    dynamic_obstacles=args.people, gif=not args.no_gif, policy=args.policy)
    print(job.table)
    if job.gif is not None:
        print(f"wrote {job.gif}")
    return 0
