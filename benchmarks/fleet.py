"""Fleet benchmark: the thesis warehouse at N = 1, 5, 10, 20, 40 robots under each
coordination mode, and the ``random`` layouts at N = 20; seeded 10-minute episodes with
the scripted controller.

Run ``python -m benchmarks.fleet`` (the spec: 20 episodes per row; hours on 2 cores) or
with ``--episodes K`` for fewer, ``--robots``/``--modes`` for a part, ``--minutes`` for
shorter episodes. Episode ``k`` of a row uses seed ``1000 + k`` (``--seed0 S``:
``S + k``, e.g. held-out seeds never used for development). Each row reports tasks
per robot-hour and in total, robot-robot contacts (pairs) and robot-shelf contacts,
deadlocks (:class:`mlb_nav_env.fleet.metrics.FleetStats`), the planning and coordination
time per tick (median and 95th percentile over every tick of the row) and env speed
(robot-steps per second of wall time, all robots counted, scripted controller and
coordination included, resets excluded). ``--out FILE`` appends one JSON line per episode
as it goes and skips the episodes already in it (resume); ``--report FILE`` prints the
tables of a saved run; ``--speed`` measures robot-steps/s at N = 20 (mapf) against
CartPole-v1 in the same process (a loaded machine shows in the ratio). The targets are
checked at the end. ``--workers K`` runs K episodes side by side in worker processes;
``--backend ray`` runs each episode as a Ray task (``--address`` joins a cluster), with
the same records seed by seed (only ``wall`` and ``planning_ms`` are clock readings).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np
from tqdm import tqdm

from benchmarks._report import check, markdown
from mlb_nav_env.jobs._backends import add_backend_args, run_tasks

ROBOTS = (1, 5, 10, 20, 40)
MODES = ("mapf", "reactive", "none")
SEED0 = 1000


def _episode(layout: str, robots: int, mode: str, seed: int, minutes: float,
             people: int, drop_slots: int | None = None) -> dict:
    from mlb_nav_env import fleet
    from mlb_nav_env.fleet.episodes import run_fleet_episode

    extra = {} if drop_slots is None else {"drop_slots": drop_slots}
    env = fleet.parallel_env(robots=robots, coordination=mode, layout=layout,
                             time_limit=minutes * 60.0, dynamic_obstacles=people, **extra)
    e = run_fleet_episode(env, seed)
    if drop_slots is not None:
        layout = f"{layout} ({drop_slots} drop slots)"
    return {"layout": layout, "robots": robots, "mode": mode, "seed": seed,
            "minutes": minutes, "people": people, "tasks": e.tasks,
            "robot_pairs": e.robot_pairs, "shelf": e.collisions_shelf,
            "agent": e.collisions_agent, "deadlocks": e.deadlocks, "seconds": e.seconds,
            "wall": e.wall, "steps": e.steps, "planning_ms": env.stats.planning_ms}


def _episode_task(job: tuple) -> dict:
    """:func:`_episode` of ``job = (layout, robots, mode, seed, minutes, people,
    drop_slots)``: one task of ``run_tasks`` (a local worker process or a Ray task)."""
    return _episode(*job[:6], drop_slots=job[6])


def _key(r: dict) -> tuple:
    return (r["layout"], r["robots"], r["mode"], r["seed"], r["minutes"], r["people"])


def _rows(results: list[dict]) -> list[dict]:
    groups: dict[tuple, list[dict]] = {}
    for r in results:
        groups.setdefault((r["layout"], r["people"], r["mode"], r["robots"], r["minutes"]),
                          []).append(r)
    out = []
    for (layout, people, mode, robots, minutes), rs in sorted(groups.items()):
        ms = np.concatenate([np.asarray(r["planning_ms"]) for r in rs])
        hours = sum(r["seconds"] for r in rs) * robots / 3600.0
        tasks = sum(r["tasks"] for r in rs)
        out.append({
            "layout": layout + (f" +{people} people" if people else ""), "mode": mode,
            "robots": robots, "minutes": minutes, "episodes": len(rs), "tasks": tasks,
            "tasks_per_episode": tasks / len(rs), "per_robot_hour": tasks / hours,
            "robot_pairs": sum(r["robot_pairs"] for r in rs),
            "shelf": sum(r["shelf"] for r in rs), "agent": sum(r["agent"] for r in rs),
            "deadlocks": sum(r["deadlocks"] for r in rs),
            "worst_collisions": max(r["robot_pairs"] + r["shelf"] for r in rs),
            "worst_deadlocks": max(r["deadlocks"] for r in rs),
            "plan_median": float(np.median(ms)), "plan_p95": float(np.percentile(ms, 95)),
            "speed": sum(r["steps"] for r in rs) * robots / sum(r["wall"] for r in rs),
        })
    return out


def report(results: list[dict]) -> str:
    """The table and the target checks of ``results`` (one dict per episode)."""
    rows = _rows(results)
    table = markdown(
        ["layout", "coordination", "N", "episodes", "tasks / episode", "tasks / robot-h",
         "robot-robot", "robot-shelf", "robot-agent", "deadlocks", "plan ms median",
         "plan ms p95", "robot-steps / s"],
        [[r["layout"], r["mode"], str(r["robots"]), str(r["episodes"]),
          f"{r['tasks_per_episode']:.1f}", f"{r['per_robot_hour']:.1f}",
          str(r["robot_pairs"]), str(r["shelf"]), str(r["agent"]), str(r["deadlocks"]),
          f"{r['plan_median']:.2f}", f"{r['plan_p95']:.2f}", f"{r['speed']:,.0f}"]
         for r in rows])
    lines = [table, "", "Targets (scripted controller):"]
    thesis = {(r["mode"], r["robots"]): r for r in rows if r["layout"] == "thesis"}
    mapf = [r for (m, n), r in thesis.items() if m == "mapf" and n <= 40]
    if mapf:
        bad = [r["robots"] for r in mapf if r["worst_collisions"] or r["worst_deadlocks"]]
        lines.append(check("mapf: zero collisions and zero deadlocks in every episode, "
                           "N <= 40", not bad,
                           f"N = {', '.join(str(r['robots']) for r in mapf)}"
                           + (f"; failing at N = {bad}" if bad else "")))
    one, twenty = thesis.get(("mapf", 1)), thesis.get(("mapf", 20))
    if one and twenty:
        ratio = (twenty["tasks_per_episode"] / one["tasks_per_episode"]
                 if one["tasks_per_episode"] else float("inf"))
        lines.append(check("throughput at N = 20 >= 12x N = 1 (mapf)", ratio >= 12.0,
                           f"{ratio:.1f}x ({twenty['tasks_per_episode']:.1f} vs "
                           f"{one['tasks_per_episode']:.1f} tasks per episode)"))
    forty = thesis.get(("mapf", 40))
    if forty:
        lines.append(check("planning at N = 40: median <= 10 ms, p95 <= 50 ms (mapf)",
                           forty["plan_median"] <= 10 and forty["plan_p95"] <= 50,
                           f"median {forty['plan_median']:.2f} ms, p95 "
                           f"{forty['plan_p95']:.2f} ms"))
    if twenty:
        lines.append(check(">= 40,000 robot-steps/s at N = 20 (mapf, coordination included)",
                           twenty["speed"] >= 40_000, f"{twenty['speed']:,.0f}"))
    return "\n".join(lines)


def speed(robots: int = 20, mode: str = "mapf", steps: int = 1500, rounds: int = 3,
          seed: int = SEED0) -> str:
    """Robot-steps/s of the fleet (scripted controller, coordination included, after 600
    warm-up steps) against ``CartPole-v1`` steps/s measured round by round in the same
    process, so that a loaded machine shows as a ratio."""
    import gymnasium as gym

    from benchmarks.env import steps_per_second
    from mlb_nav_env import fleet

    cart = gym.make("CartPole-v1")
    cart_actions = np.random.default_rng(0).integers(0, 2, 20_000)
    env = fleet.parallel_env(robots=robots, coordination=mode)
    ctrl = None
    cart_sps, fleet_sps = [], []
    for r in tqdm(range(rounds), desc="speed rounds", file=sys.stderr):
        cart_sps.append(steps_per_second(cart, cart_actions, r))
        env.reset(seed=seed + r)
        ctrl = fleet.FleetController(env)
        for _ in range(600):
            env.step_array(ctrl.array())
        t0 = time.perf_counter()
        for _ in range(steps):
            env.step_array(ctrl.array())
        fleet_sps.append(robots * steps / (time.perf_counter() - t0))
    c, f = float(np.median(cart_sps)), float(np.median(fleet_sps))
    return markdown(["measure", "median of rounds"], [
        ["CartPole-v1 steps/s", f"{c:,.0f}"],
        [f"fleet robot-steps/s, thesis, N = {robots}, {mode}", f"{f:,.0f}"],
        ["fleet robot-steps / CartPole-v1 steps", f"{f / c:.3f}"],
    ])


def _load(path: Path | None) -> list[dict]:
    if path is None or not path.exists():
        return []
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--episodes", type=int, default=20, help="episodes per row (default 20)")
    ap.add_argument("--robots", type=int, nargs="+", default=list(ROBOTS))
    ap.add_argument("--modes", nargs="+", default=list(MODES), choices=MODES)
    ap.add_argument("--minutes", type=float, default=10.0, help="simulated minutes")
    ap.add_argument("--random-robots", type=int, default=20,
                    help="N of the random-layout rows (0: none)")
    ap.add_argument("--people", type=int, default=0,
                    help="moving people and forklifts in extra thesis mapf rows at N = 10")
    ap.add_argument("--drop-slots", type=int, default=None,
                    help="drop spots per station or dock (default: the env's, 3)")
    ap.add_argument("--seed0", type=int, default=SEED0,
                    help=f"seed of each row's first episode (default {SEED0})")
    ap.add_argument("--out", type=Path, help="append one JSON line per episode (resume)")
    ap.add_argument("--report", type=Path, help="print the tables of a saved run and stop")
    ap.add_argument("--speed", action="store_true",
                    help="only the speed at N = 20 (mapf) against CartPole-v1, and stop")
    ap.add_argument("--workers", type=int, default=1,
                    help="episodes run side by side (default 1: in this process)")
    add_backend_args(ap)
    args = ap.parse_args(argv)
    if args.speed:
        print(speed())
        return 0
    if args.report is not None:
        print(report(_load(args.report)))
        return 0
    if args.episodes < 1 or args.minutes <= 0 or any(n < 1 for n in args.robots):
        ap.error("--episodes, --minutes and --robots must be positive")
    if args.workers < 1:
        ap.error("--workers must be >= 1")
    jobs = [("thesis", n, m, 0) for m in args.modes for n in args.robots]
    if args.random_robots:
        jobs += [("random", args.random_robots, m, 0) for m in args.modes]
    if args.people:
        jobs.append(("thesis", 10, "mapf", args.people))
    def label(lay: str) -> str:
        return lay if args.drop_slots is None else f"{lay} ({args.drop_slots} drop slots)"

    todo = [(lay, n, m, args.seed0 + k, args.minutes, p) for lay, n, m, p in jobs
            for k in range(args.episodes)]
    wanted = {(label(lay), n, m, s, mi, p) for lay, n, m, s, mi, p in todo}
    results = [r for r in _load(args.out) if _key(r) in wanted]
    done = {_key(r) for r in results}
    todo = [j for j in todo if (label(j[0]), *j[1:]) not in done]
    # in this process, --workers local processes, or Ray tasks (--backend ray): the same
    # records seed by seed but for the clock fields (wall, planning_ms)
    with tqdm(total=len(todo), desc="fleet episodes", unit="ep", file=sys.stderr) as bar:
        for r in run_tasks(_episode_task, [(*j, args.drop_slots) for j in todo],
                           backend=args.backend, workers=args.workers, address=args.address):
            bar.update(1)
            bar.set_postfix_str(f"{r['layout']} N={r['robots']} {r['mode']} seed {r['seed']}")
            results.append(r)
            if args.out is not None:
                with args.out.open("a") as f:
                    f.write(json.dumps(r) + "\n")
    print(f"python -m benchmarks.fleet --episodes {args.episodes} --minutes {args.minutes:g}"
          + (f" --seed0 {args.seed0}" if args.seed0 != SEED0 else ""))
    print(report(results))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
