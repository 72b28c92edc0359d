"""Dynamic, partially known warehouses: success, collisions and replanning, measured.

Run ``python -m benchmarks.dynamic`` (the study of issue 7: 200 seeded episodes for each
number of moving agents, each ``map_knowledge`` and each controller setting; about an
hour on two cores). ``--episodes``, ``--agents``, ``--knowledge``, ``--layout`` and
``--resolution`` shrink or move it; ``--quick`` is a smoke run. With ``--out``, each batch
of episodes goes to ``<out stem>.partial.jsonl`` as it arrives, and ``--resume`` carries
an interrupted run on from it.

Every episode is ``MLBWarehouseDynamic-v0`` (4 pallets, 32 lidar rays) driven by the
scripted :class:`mlb_nav_env.PurePursuit`, with the reset seeds S..S+N-1 (``--seed S``,
default 0): every setting meets the same layouts, trips, pallets and agent routes. The
settings are the scripted controller without replanning (it follows its first MLB A*
plan) and with replanning (the navigation stack, ``replan_period`` 1 s and whenever the
path ahead is blocked) on each planner: Dijkstra, A*, bidirectional A*, MLB A* and D* Lite.

Reported per setting: success rate, collision rate (and how many with an agent), mean
time to goal of the successful episodes, replans per episode, and the median and 95th
percentile of the replanning time (every replan that found a path, pooled; for D* Lite
its repair work on map changes is included). The replanning times are wall clock on a
shared machine; the ratio of MLB A* to Dijkstra is taken within one run.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from benchmarks._report import check, markdown
from mlb_nav_env.jobs._backends import BACKENDS, run_tasks
from mlb_nav_env.jobs._partial import open_partial, read_partial, write_lines
from mlb_nav_env.navigation import RECOVERIES

AGENTS = (0, 5, 10, 20)
KNOWLEDGE = ("full", "static_only", "partial")
#: (label, planner, replanning)
SETTINGS = (
    ("no replanning", "mlb_astar", False),
    ("dijkstra", "dijkstra", True),
    ("astar", "astar", True),
    ("bidirectional_astar", "bidirectional_astar", True),
    ("mlb_astar", "mlb_astar", True),
    ("dstar_lite", "dstar_lite", True),
)
_CHUNK = 25


@dataclass
class Cell:
    """The episodes of one (agents, knowledge, setting)."""

    agents: int
    knowledge: str
    setting: str
    episodes: int = 0
    success: int = 0
    collisions: int = 0
    agent_collisions: int = 0
    truncated: int = 0
    goal_times: list[float] = field(default_factory=list)
    replans: list[int] = field(default_factory=list)
    failed_replans: int = 0
    replan_seconds: list[float] = field(default_factory=list)
    #: Recovery behaviours run, by name (clear, rotate, backup, wait), over the episodes.
    recoveries: dict[str, int] = field(default_factory=dict)
    #: One record per episode that did not reach the goal (see :func:`failure`).
    failures: list[dict[str, Any]] = field(default_factory=list)
    #: What a results file keeps of the lists above (their raw values go to its ``.npz``):
    #: goal_time_mean [s], replans_mean, replan_median [s], replan_p95 [s] (None: none).
    stats: dict[str, float | None] | None = None

    def _stat(self, name: str, values: list, fn) -> float:
        if values:
            return float(fn(values))
        got = (self.stats or {}).get(name)
        return np.nan if got is None else float(got)

    def goal_time_mean(self) -> float:
        """Mean time to goal [s] of the successful episodes (nan without one)."""
        return self._stat("goal_time_mean", self.goal_times, np.mean)

    def replans_mean(self) -> float:
        """Replans per episode (nan without episodes)."""
        return self._stat("replans_mean", self.replans, np.mean)

    def replan_median(self) -> float:
        """Median replanning time [s] (nan without replans)."""
        return self._stat("replan_median", self.replan_seconds, np.median)

    def replan_p95(self) -> float:
        """95th percentile of the replanning times [s] (nan without replans)."""
        return self._stat("replan_p95", self.replan_seconds, lambda v: np.percentile(v, 95))

    def summary_stats(self) -> dict[str, float | None]:
        """:attr:`stats` of this cell (None for what it has none of)."""
        def v(x: float) -> float | None:
            return None if np.isnan(x) else x

        return {"goal_time_mean": v(self.goal_time_mean()), "replans_mean": v(self.replans_mean()),
                "replan_median": v(self.replan_median()), "replan_p95": v(self.replan_p95())}

    def add(self, other: Cell) -> None:
        for name, n in other.recoveries.items():
            self.recoveries[name] = self.recoveries.get(name, 0) + n
        for name in ("episodes", "success", "collisions", "agent_collisions", "truncated",
                     "failed_replans"):
            setattr(self, name, getattr(self, name) + getattr(other, name))
        self.goal_times += other.goal_times
        self.failures += other.failures
        self.replans += other.replans
        self.replan_seconds += other.replan_seconds

    def row(self) -> list[str]:
        n = max(self.episodes, 1)
        med, p95 = self.replan_median() * 1e3, self.replan_p95() * 1e3
        return [
            str(self.agents), self.knowledge, self.setting, str(self.episodes),
            f"{100 * self.success / n:.1f} %",
            f"{100 * self.collisions / n:.1f} % ({self.agent_collisions})",
            _num(self.goal_time_mean(), ".1f"),
            _num(self.replans_mean(), ".1f"),
            "-" if np.isnan(med) else f"{med:.2f}",
            "-" if np.isnan(p95) else f"{p95:.2f}",
            f"{100 * self.truncated / n:.1f} %",
            " / ".join(f"{self.recoveries.get(k, 0) / n:.2f}" for k in RECOVERIES),
        ]


def _num(x: float, fmt: str) -> str:
    return "-" if np.isnan(x) else format(x, fmt)


HEADER = ["agents", "knowledge", "controller", "episodes", "success", "collisions (agent)",
          "time to goal [s]", "replans / ep", "replan median [ms]", "replan p95 [ms]",
          "time-outs", "recoveries / ep: clear / rotate / backup / wait"]


def run_task(task: tuple) -> Cell:
    """Run the episodes ``first .. first + count - 1`` of one setting (in a worker
    process); ``task`` is (agents, knowledge, setting, first, count, env_kw), and
    optionally keyword arguments of the controller."""
    os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
    import gymnasium as gym

    import mlb_nav_env

    agents, knowledge, setting, first, count, env_kw = task[:6]
    policy_kw = task[6] if len(task) > 6 else {}
    _, planner, replanning = next(s for s in SETTINGS if s[0] == setting)
    env = gym.make(mlb_nav_env.DYNAMIC_ENV_ID, dynamic_obstacles=agents,
                   map_knowledge=knowledge, replanning=replanning, planner=planner, **env_kw)
    policy = mlb_nav_env.PurePursuit.for_env(env, **policy_kw)
    nav = env.unwrapped.navigator
    dt = env.unwrapped.config.dt
    out = Cell(agents, knowledge, setting)
    for seed in range(first, first + count):
        obs, info = env.reset(seed=seed)
        steps = 0
        while True:
            obs, _, terminated, truncated, info = env.step(policy(obs))
            steps += 1
            if terminated or truncated:
                break
        out.episodes += 1
        out.success += bool(info["is_success"])
        out.collisions += bool(info["collision"])
        out.agent_collisions += bool(info["collided_with_agent"])
        out.truncated += bool(truncated and not terminated)
        if info["is_success"]:
            out.goal_times.append(steps * dt)
        out.replans.append(nav.stats.replans)
        out.failed_replans += nav.stats.failed
        out.replan_seconds += nav.stats.times
        for name, n in nav.stats.recoveries.items():
            out.recoveries[name] = out.recoveries.get(name, 0) + n
        if not info["is_success"]:
            out.failures.append(failure(env.unwrapped, seed, info, steps))
    env.close()
    return out


def failure(env: Any, seed: int, info: dict[str, Any], steps: int) -> dict[str, Any]:
    """What an episode that did not reach its goal ended in: ``kind`` ("agent": a
    collision with a moving agent, "static": with a shelf, wall or pallet, "time-out"),
    the robot's speed and turn rate, and for an agent collision the agent's kind, speed
    and how fast it drove towards the robot ([m/s], negative: away); for a time-out the
    distance left to the goal and how long the robot had been within 0.5 m of where it
    ended."""
    w = env.world
    nav = env.navigator
    x, y, _ = w.pose
    rec: dict[str, Any] = {
        "seed": seed, "t": round(steps * env.config.dt, 1),
        "kind": ("agent" if info["collided_with_agent"] else "static" if info["collision"]
                 else "time-out"),
        "v": round(w.speed, 2), "w": round(w.turn_rate, 2),
        "x": round(x, 2), "y": round(y, 2),
        "to_goal": round(float(info["distance_to_goal"]), 1),
        "replans": nav.stats.replans, "failed_replans": nav.stats.failed,
        "recoveries": dict(nav.stats.recoveries),
    }
    if info["collided_with_agent"]:
        i, ag = w.agent_hit, w.agents
        way, v = float(ag.travel_heading[i]), float(ag.speed[i])
        dx, dy = x - float(ag.xy[i, 0]), y - float(ag.xy[i, 1])
        d = max(math.hypot(dx, dy), 1e-9)
        rec.update(agent=ag.kinds[i], agent_v=round(v, 2),
                   agent_towards=round(v * (math.cos(way) * dx + math.sin(way) * dy) / d, 2))
    elif not info["collision"]:
        rec["stuck_for"] = round(steps * env.config.dt - nav._anchor_t, 1)
    return rec


def _run_indexed(item: tuple[int, tuple]) -> tuple[int, Cell]:
    """``(i, run_task(task))`` for ``item = (i, task)``: the results keep their place."""
    return item[0], run_task(item[1])


def run(agents: tuple[int, ...], knowledge: tuple[str, ...], settings: tuple[str, ...],
        episodes: int, env_kw: dict[str, Any], workers: int, seed: int = 0,
        backend: str = "local", address: str | None = None,
        partial: str | Path | None = None, resume: bool = False) -> list[Cell]:
    """Every (agents, knowledge, setting) over the ``episodes`` seeds ``seed``,
    ``seed + 1``, ..., in ``workers`` processes (``backend="local"``) or as Ray tasks
    (``backend="ray"``, on the cluster at ``address`` or a local Ray with ``workers``
    CPUs). The cells are the same either way but for the replanning times (wall clock).

    With ``partial``, each batch of episodes is appended to that JSON-lines file as it
    arrives; with ``resume`` too, the batches already in it (the same ``env_kw``, setting
    and seeds) are taken from it and not run again."""
    tasks = [(a, k, s, seed + first, min(_CHUNK, episodes - first), env_kw)
             for a in agents for k in knowledge for s in settings
             for first in range(0, episodes, _CHUNK)]
    cells = {(a, k, s): Cell(a, k, s) for a in agents for k in knowledge for s in settings}
    header = {"env_kw": env_kw}
    done: dict[str, dict] = {}
    if partial is not None and resume:
        done = {json.dumps(rec["task"]): rec
                for rec in read_partial(partial, header, "other --layout or --resolution")}
    parts: list[tuple[int, Cell]] = []
    kept, todo = [], []
    for i, t in enumerate(tasks):
        rec = done.get(json.dumps(list(t[:5])))
        if rec is None:
            todo.append((i, t))
        else:
            kept.append(rec)
            parts.append((i, Cell(**rec["cell"])))
    log = open_partial(partial, header, kept) if partial is not None else None
    try:
        for part in tqdm(run_tasks(_run_indexed, todo, backend=backend, workers=workers,
                                   address=address), total=len(tasks), initial=len(kept),
                         desc="episode batches", unit="batch"):
            parts.append(part)
            if log is not None:
                write_lines(log, [{"task": list(tasks[part[0]][:5]),
                                   "cell": asdict(part[1])}])
    finally:
        if log is not None:
            log.close()
    # Added in task order, whatever order they arrived in: the pooled lists are the same
    # on every backend and every run.
    for _, part in sorted(parts, key=lambda p: p[0]):
        cells[(part.agents, part.knowledge, part.setting)].add(part)
    return [cells[(a, k, s)] for a in agents for k in knowledge for s in settings]


SUMMARY = ["agents", "knowledge", "success: no replanning / MLB A* replanning",
           "collisions: no replanning / MLB A*", "time to goal [s]: no replanning / MLB A*",
           "replans / ep", "replan median [ms]: MLB A* / A* / D* Lite / Dijkstra",
           "Dijkstra / MLB A*"]


def summary(cells: list[Cell]) -> list[list[str]]:
    """One row per (agents, knowledge): the controller without and with MLB A* replanning,
    and the median replanning times of the planners side by side."""
    by = {(c.agents, c.knowledge, c.setting): c for c in cells}

    def rate(c: Cell, n: int) -> str:
        return f"{100 * n / max(c.episodes, 1):.1f} %"

    def goal(c: Cell) -> str:
        return _num(c.goal_time_mean(), ".1f")

    def med(c: Cell | None) -> float:
        return c.replan_median() * 1e3 if c else np.nan

    rows = []
    for a, k in dict.fromkeys((c.agents, c.knowledge) for c in cells):
        none, mlb = by.get((a, k, "no replanning")), by.get((a, k, "mlb_astar"))
        if none is None or mlb is None:
            continue
        times = [med(by.get((a, k, s))) for s in ("mlb_astar", "astar", "dstar_lite", "dijkstra")]
        rows.append([
            str(a), k, f"{rate(none, none.success)} / {rate(mlb, mlb.success)}",
            f"{rate(none, none.collisions)} / {rate(mlb, mlb.collisions)}",
            f"{goal(none)} / {goal(mlb)}", f"{mlb.replans_mean():.1f}",
            " / ".join(f"{t:.2f}" for t in times),
            f"{times[3] / times[0]:.1f}x" if times[0] > 0 else "-",
        ])
    return rows


def targets(cells: list[Cell]) -> list[str]:
    """The issue's targets at 10 agents: success >= 90 % with replanning, MLB A*
    replanning >= 10x faster than Dijkstra's (ratio of medians)."""
    lines = []
    by = {(c.agents, c.knowledge, c.setting): c for c in cells}
    for k in KNOWLEDGE:
        mlb = by.get((10, k, "mlb_astar"))
        dij = by.get((10, k, "dijkstra"))
        if mlb is not None and mlb.episodes:
            rate = mlb.success / mlb.episodes
            lines.append(check(f"10 agents, {k}: success with MLB A* replanning >= 90 %",
                               rate >= 0.9, f"{100 * rate:.1f} %"))
        if (mlb is not None and dij is not None and np.isfinite(mlb.replan_median())
                and np.isfinite(dij.replan_median())):
            ratio = dij.replan_median() / mlb.replan_median()
            lines.append(check(f"10 agents, {k}: MLB A* replans >= 10x faster than Dijkstra",
                               ratio >= 10.0, f"{ratio:.1f}x (medians "
                               f"{1e3 * mlb.replan_median():.2f} vs "
                               f"{1e3 * dij.replan_median():.2f} ms)"))
    return lines


FAILURES = ["agents", "knowledge", "controller", "seed", "t [s]", "kind", "robot v / w",
            "agent: kind, v, towards the robot [m/s]", "to goal [m]", "stuck for [s]",
            "replans (failed)", "recoveries: clear / rotate / backup / wait"]


def failure_rows(cells: list[Cell]) -> list[list[str]]:
    """One row per failed episode of the replanning settings."""
    rows = []
    for c in cells:
        if c.setting == "no replanning":
            continue
        for f in c.failures:
            rec = f.get("recoveries", {})
            rows.append([
                str(c.agents), c.knowledge, c.setting, str(f["seed"]), f"{f['t']:.1f}",
                f["kind"], f"{f['v']:.2f} / {f['w']:.2f}",
                (f"{f['agent']}, {f['agent_v']:.2f}, {f['agent_towards']:.2f}"
                 if "agent" in f else "-"),
                f"{f['to_goal']:.1f}", str(f.get("stuck_for", "-")),
                f"{f['replans']} ({f['failed_replans']})",
                " / ".join(str(rec.get(k, 0)) for k in RECOVERIES),
            ])
    return rows


def print_tables(cells: list[Cell], failures: bool = False) -> None:
    """The full table, the summary and the target checks (and, with ``failures``, one
    row per failed episode of the replanning settings)."""
    print(markdown(HEADER, [c.row() for c in cells]))
    if failures:
        rows = failure_rows(cells)
        print()
        print(markdown(FAILURES, rows) if rows else "no failed episodes")
    rows = summary(cells)
    if rows:
        print()
        print(markdown(SUMMARY, rows))
    lines = targets(cells)
    if lines:
        print()
        print("\n".join(lines))


def save_cells(cells: list[Cell], out: str | Path, meta: dict) -> list[Path]:
    """A small JSON summary (every figure the tables print) at ``out``, and the raw
    per-replan times [s], compressed, in ``out`` with ``.npz`` for its suffix."""
    path = Path(out)
    path.parent.mkdir(parents=True, exist_ok=True)
    rows, raw_lists = [], {}
    for i, c in enumerate(cells):
        d = asdict(c)
        d["stats"] = c.summary_stats()
        for name, dtype in _RAW.items():
            raw_lists[f"{name}_{i}"] = np.asarray(d.pop(name), dtype=dtype)
        rows.append(d)
    path.write_text(json.dumps({**meta, "cells": rows}, indent=0))
    raw = path.with_suffix(".npz")
    np.savez_compressed(raw, **raw_lists)
    return [path, raw]


#: The per-episode and per-replan lists a results file keeps in its .npz (and their types).
_RAW = {"goal_times": np.float64, "replans": np.int64, "replan_seconds": np.float64}


def load_cells(path: str | Path, *, raw: bool = False) -> list[Cell]:
    """The cells of a file of :func:`save_cells`: the figures of the tables (from the
    JSON alone), and with ``raw=True`` the per-episode and per-replan lists of the
    ``.npz`` beside it. Older files with the lists in the JSON load as they are."""
    path = Path(path)
    data = json.loads(path.read_text())
    lists = np.load(path.with_suffix(".npz")) if raw else None
    cells = []
    for i, d in enumerate(data["cells"]):
        d = dict(d)
        if lists is not None:
            for name in _RAW:
                d[name] = lists[f"{name}_{i}"].tolist()
        cells.append(Cell(**d))
    return cells


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=200)
    ap.add_argument("--seed", type=int, default=0,
                    help="reset seed of the first episode (the episodes are seed..seed+N-1)")
    ap.add_argument("--agents", type=int, nargs="+", default=list(AGENTS))
    ap.add_argument("--knowledge", nargs="+", default=list(KNOWLEDGE), choices=KNOWLEDGE)
    ap.add_argument("--settings", nargs="+", default=[s[0] for s in SETTINGS],
                    choices=[s[0] for s in SETTINGS])
    ap.add_argument("--layout", default="random", help="layout name (default: random pool)")
    ap.add_argument("--resolution", type=float, default=0.1, help="[m/cell]")
    ap.add_argument("--workers", type=int, default=min(2, os.cpu_count() or 1))
    ap.add_argument("--backend", choices=BACKENDS, default="local",
                    help="local: --workers spawn processes; ray: one Ray task per batch of "
                         f"{_CHUNK} episodes (default: local)")
    ap.add_argument("--address", default=None,
                    help="with --backend ray: the cluster (e.g. auto); default: RAY_ADDRESS, "
                         "else a local Ray with --workers CPUs")
    ap.add_argument("--out", default=None,
                    help="write the cells as JSON here (and each batch, as it arrives, to "
                         "the same name with .partial.jsonl for its suffix)")
    ap.add_argument("--resume", action="store_true",
                    help="with --out: take the batches already in its .partial.jsonl (an "
                         "interrupted run leaves it) instead of running them again")
    ap.add_argument("--quick", action="store_true", help="4 episodes, 10 agents, static_only")
    ap.add_argument("--replan-check", choices=("on", "off"), default=None,
                    help="EnvConfig.replan_check for every episode (default: the env's)")
    ap.add_argument("--failures", action="store_true",
                    help="also list every failed episode of the replanning settings")
    ap.add_argument("--report", default=None,
                    help="print the tables of a JSON file written by --out, run nothing")
    args = ap.parse_args(argv)
    if args.report:
        print_tables(load_cells(args.report), args.failures)
        return 0
    if args.seed < 0 or args.episodes < 1 or args.workers < 1:
        ap.error("--seed must be >= 0, --episodes and --workers >= 1")
    if args.resume and not args.out:
        ap.error("--resume needs --out (the partial file sits beside it)")
    if args.quick:
        args.episodes, args.agents, args.knowledge = 4, [10], ["static_only"]
    env_kw = {"layout": args.layout, "resolution": args.resolution}
    if args.replan_check is not None:
        env_kw["replan_check"] = args.replan_check == "on"
    partial = Path(args.out).with_suffix(".partial.jsonl") if args.out else None
    t0 = time.perf_counter()
    try:
        cells = run(tuple(args.agents), tuple(args.knowledge), tuple(args.settings),
                    args.episodes, env_kw, args.workers, args.seed, args.backend,
                    args.address, partial=partial, resume=args.resume)
    except ValueError as e:  # a partial file of other settings
        ap.error(str(e))
    wall = time.perf_counter() - t0
    print(f"MLBWarehouseDynamic-v0, layout {args.layout!r} at {args.resolution} m/cell, "
          f"{args.episodes} episodes per row (seeds {args.seed}.."
          f"{args.seed + args.episodes - 1}), {wall:.0f} s on {args.backend} "
          f"({args.workers} workers)\n")
    print_tables(cells, args.failures)
    if args.out:
        for path in save_cells(cells, args.out, {"args": vars(args), "seconds": wall}):
            print(f"\nwrote {path}")
        partial.unlink(missing_ok=True)  # all in --out now
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
