"""A fleet policy shared by every robot, driving each along its coordinated waypoints, then
a comparison with the scripted controller on the same seeded episodes (headless, CPU, one
torch thread). Two methods:

``--method dagger`` (the shipped policy): behaviour cloning of the scripted controller
into an SB3 PPO ``MlpPolicy`` (128 x 128), then DAgger rounds
(:mod:`mlb_nav_env.fleet.imitation`); after each round the policy alone is scored on
validation seeds (500 ..), and the best round is kept.

    python examples/train_fleet.py --method dagger --card policies/fleet_dagger_mapf.json \
        --save policies/fleet_dagger_mapf.zip            # the shipped policy
    python examples/train_fleet.py --method dagger --bc-episodes 1 --rounds 1 --minutes 0.3

``--method ppo``: parameter-shared PPO from scratch (SB3 through SuperSuit's
``pettingzoo_env_to_vec_env_v1`` and ``concat_vec_envs_v1``: each robot is one entry of
the vector env).

    python examples/train_fleet.py --timesteps 200000        # tens of minutes on 2 cores
    python examples/train_fleet.py --timesteps 2048 --robots 2 --minutes 0.5

PPO writes ``<out>/fleet_ppo.zip``, ``<out>/curve.csv`` (robot-steps, mean episode return
per robot, tasks per robot-hour of the finished episodes) and ``<out>/curve.png``; DAgger
writes ``<out>/fleet_dagger.zip``, ``<out>/curve.csv`` (one row per round) and
``<out>/curve.png``.
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path
from typing import Any

import numpy as np


def _make_vec(args: argparse.Namespace, seed: int) -> Any:
    import supersuit as ss

    from mlb_nav_env import fleet

    env = fleet.parallel_env(robots=args.robots, coordination=args.coordination,
                             time_limit=args.minutes * 60.0, layout=args.layout)
    env.reset(seed=seed)
    vec = ss.pettingzoo_env_to_vec_env_v1(env)
    return ss.concat_vec_envs_v1(vec, args.n_envs, num_cpus=0, base_class="stable_baselines3")


class _Policy:
    """The trained model as a fleet controller (env -> actions of every robot)."""

    def __init__(self, model: Any) -> None:
        self.model = model

    def __call__(self, env: Any) -> dict[str, np.ndarray]:
        act, _ = self.model.predict(env.world.obs, deterministic=True)
        return {a: act[i] for i, a in enumerate(env.possible_agents)}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--method", choices=("ppo", "dagger"), default="ppo")
    p.add_argument("--timesteps", type=int, default=200_000, help="robot-steps of training")
    p.add_argument("--robots", type=int, default=6)
    p.add_argument("--coordination", default="mapf")
    p.add_argument("--minutes", type=float, default=2.0, help="simulated minutes per episode")
    p.add_argument("--n-envs", type=int, default=1, help="fleets stepped side by side")
    p.add_argument("--layout", default="thesis")
    p.add_argument("--eval-episodes", type=int, default=3)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", default="out/train_fleet")
    g = p.add_argument_group("dagger")
    g.add_argument("--train-robots", default="6,10,14", help="fleet sizes of the episodes")
    g.add_argument("--bc-episodes", type=int, default=6, help="expert episodes first")
    g.add_argument("--rounds", type=int, default=5, help="DAgger rounds")
    g.add_argument("--episodes-per-round", type=int, default=3)
    g.add_argument("--noise", type=float, default=0.3,
                   help="noise on the expert's driven actions in the first episodes")
    g.add_argument("--beta", type=float, default=0.25,
                   help="first DAgger round's share of expert actions (halved each round)")
    g.add_argument("--epochs", type=int, default=10, help="epochs of each fit")
    g.add_argument("--lr", type=float, default=1e-3, help="Adam learning rate of each fit")
    g.add_argument("--lr-decay", action="store_true",
                   help="learning rate falls linearly to 0 over each fit")
    g.add_argument("--val-episodes", type=int, default=3,
                   help="validation episodes per round (seeds 500 ..), policy alone")
    g.add_argument("--val-minutes", type=float, default=5.0)
    g.add_argument("--eval-robots", type=int, default=10,
                   help="fleet size of the validation and final comparison")
    g.add_argument("--eval-minutes", type=float, default=10.0,
                   help="simulated minutes of each final comparison episode")
    g.add_argument("--eval-seed", type=int, default=1000,
                   help="first held-out seed of the final comparison")
    g.add_argument("--save", default=None, help="also copy the model here")
    g.add_argument("--card", default=None, help="write the policy card (JSON) here")
    args = p.parse_args(argv)
    if args.method == "dagger":
        return _imitate(args, argv)

    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.utils import set_random_seed
    from stable_baselines3.common.vec_env import VecMonitor

    from mlb_nav_env import fleet
    from mlb_nav_env.fleet.episodes import run_fleet_episode
    from mlb_nav_env.jobs import line_charts

    torch.set_num_threads(1)
    set_random_seed(args.seed)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    vec = VecMonitor(_make_vec(args, args.seed))
    rows: list[tuple[int, float, float]] = []
    hours = args.minutes / 60.0

    class Curve(BaseCallback):
        def _on_rollout_end(self) -> None:
            buf = self.model.ep_info_buffer
            if buf:
                ret = float(np.mean([e["r"] for e in buf]))
                rows.append((self.num_timesteps, ret, float("nan")))

        def _on_step(self) -> bool:
            for info in self.locals.get("infos", []):
                if "episode" in info and "tasks_done" in info:
                    r = rows[-1][1] if rows else float("nan")
                    rows.append((self.num_timesteps, r, info["tasks_done"] / hours))
            return True

    n_steps = max(64, min(512, args.timesteps // max(1, vec.num_envs)))
    model = PPO("MlpPolicy", vec, n_steps=n_steps, batch_size=min(256, n_steps * vec.num_envs),
                learning_rate=3e-4, gamma=0.99, verbose=0)  # seeded below: SuperSuit's
    # vector env has no seed() for PPO(seed=...); the fleet was reset with the seed.
    model.learn(total_timesteps=args.timesteps, callback=Curve())
    model.save(out / "fleet_ppo.zip")
    vec.close()

    with (out / "curve.csv").open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["robot_steps", "mean_episode_return", "tasks_per_robot_hour"])
        w.writerows(rows)
    ret = [(s, r) for s, r, t in rows if np.isnan(t)]
    thr = [(s, t) for s, _, t in rows if not np.isnan(t)]
    from PIL import Image

    img = line_charts([
        ("PPO on the fleet", "mean episode return per robot",
         [("PPO", [s for s, _ in ret], [r for _, r in ret], (30, 90, 200))]),
        ("throughput of finished episodes", "tasks per robot-hour",
         [("PPO", [s for s, _ in thr], [t for _, t in thr], (200, 60, 30))]),
    ], "robot-steps")
    Image.fromarray(img).save(out / "curve.png")

    print("| controller | episodes | tasks / robot-h | robot-robot | robot-shelf | deadlocks |")
    print("|---|---|---|---|---|---|")
    for name, ctrl in (("scripted", None), ("PPO", _Policy(model))):
        eps = []
        for k in range(args.eval_episodes):
            env = fleet.parallel_env(robots=args.robots, coordination=args.coordination,
                                     time_limit=args.minutes * 60.0, layout=args.layout)
            eps.append(run_fleet_episode(env, 50_000 + k, controller=ctrl))
        print(f"| {name} | {len(eps)} | {np.mean([e.tasks_per_robot_hour for e in eps]):.1f} | "
              f"{sum(e.robot_pairs for e in eps)} | {sum(e.collisions_shelf for e in eps)} | "
              f"{sum(e.deadlocks for e in eps)} |")
    print(f"wrote {out / 'fleet_ppo.zip'}, {out / 'curve.csv'}, {out / 'curve.png'}")
    return 0


def _imitate(args: argparse.Namespace, argv: list[str] | None) -> int:
    """Behaviour cloning + DAgger; the best round on the validation seeds is kept."""
    import copy
    import json
    import shutil
    import sys
    import time

    import torch
    from PIL import Image

    from mlb_nav_env import fleet
    from mlb_nav_env.fleet.episodes import run_fleet_episode
    from mlb_nav_env.fleet.imitation import (
        DaggerConfig,
        FleetPolicy,
        compare,
        comparison_table,
        dagger,
    )
    from mlb_nav_env.jobs import line_charts

    torch.set_num_threads(1)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    coord = {"coordination": args.coordination, "layout": args.layout}
    val_seeds = range(500, 500 + args.val_episodes)
    val_kwargs = dict(robots=args.eval_robots, time_limit=args.val_minutes * 60.0, **coord)

    def score(ctrl: Any) -> dict[str, float]:
        eps = [run_fleet_episode(fleet.parallel_env(**val_kwargs), s, controller=ctrl)
               for s in val_seeds]
        hours = sum(e.robots * e.seconds for e in eps) / 3600.0
        return {"tasks": sum(e.tasks for e in eps), "tasks_per_robot_hour":
                sum(e.tasks for e in eps) / hours,
                "collisions": sum(e.robot_pairs + e.collisions_shelf for e in eps),
                "deadlocks": sum(e.deadlocks for e in eps)}

    scripted_val = score(None)
    kept: list[dict[str, Any]] = []

    def evaluate(policy: Any) -> dict[str, float]:
        r = score(policy)
        kept.append(copy.deepcopy(policy.model.policy.state_dict()))
        print(f"round {len(kept) - 1}: validation {r}", flush=True)
        return r

    cfg = DaggerConfig(
        env_kwargs={**coord, "time_limit": args.minutes * 60.0},
        robots=tuple(int(r) for r in args.train_robots.split(",")),
        bc_episodes=args.bc_episodes, rounds=args.rounds,
        episodes_per_round=args.episodes_per_round, noise=args.noise, beta=args.beta,
        epochs=args.epochs, learning_rate=args.lr, lr_decay=args.lr_decay, seed=args.seed)
    t0 = time.perf_counter()
    model, curve = dagger(cfg, evaluate=evaluate)
    train_s = time.perf_counter() - t0

    def rank(k: int) -> tuple[float, float]:  # clean rounds first, then throughput
        e = curve[k].eval
        return (-(e["collisions"] + e["deadlocks"]), e["tasks"])

    best = max(range(len(curve)), key=rank)
    model.policy.load_state_dict(kept[best])
    path = out / "fleet_dagger.zip"
    model.save(path)
    if args.save:
        Path(args.save).parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(path, args.save)

    rows = [[c.round, c.samples, f"{c.loss:.5f}", c.beta, f"{c.rollout_tasks_per_robot_hour:.2f}",
             c.rollout_collisions, c.eval["tasks"], f"{c.eval['tasks_per_robot_hour']:.2f}",
             c.eval["collisions"], c.eval["deadlocks"], f"{c.seconds:.0f}"] for c in curve]
    with (out / "curve.csv").open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["round", "samples", "loss", "beta", "rollout_tasks_per_robot_hour",
                    "rollout_collisions", "val_tasks", "val_tasks_per_robot_hour",
                    "val_collisions", "val_deadlocks", "seconds"])
        w.writerows(rows)
    xs = [c.samples for c in curve]
    img = line_charts([
        ("validation throughput (policy alone)", "tasks per robot-hour",
         [("policy", xs, [c.eval["tasks_per_robot_hour"] for c in curve], (30, 90, 200)),
          ("scripted", [xs[0], xs[-1]], [scripted_val["tasks_per_robot_hour"]] * 2,
           (120, 120, 120))]),
        ("imitation loss", "mean squared error",
         [("fit", xs, [c.loss for c in curve], (200, 60, 30))]),
    ], "robot-steps of expert-labelled data")
    Image.fromarray(img).save(out / "curve.png")
    print(f"scripted on the validation seeds: {scripted_val}; kept round {best}")

    # evaluated as it ships: behind FleetPolicy.load's speed shield (the rounds above are
    # scored without it)
    pol = FleetPolicy(model, shield=True)
    seeds = range(args.eval_seed, args.eval_seed + args.eval_episodes)
    rows_cmp = compare(pol, seeds, robots=args.eval_robots, minutes=args.eval_minutes, **coord)
    table = comparison_table(rows_cmp)
    print(table)
    if args.card:  # a short run the tests replay
        short = run_fleet_episode(fleet.parallel_env(robots=10, time_limit=120.0, **coord),
                                  args.eval_seed, controller=pol)
        card = _card(args, argv, cfg, curve, best, scripted_val, rows_cmp, short, train_s,
                     table)
        Path(args.card).write_text(json.dumps(card, indent=2) + "\n")
        print(f"wrote {args.card}")
    print(f"wrote {path}, {out / 'curve.csv'}, {out / 'curve.png'}", file=sys.stderr)
    return 0


def _card(args: argparse.Namespace, argv: list[str] | None, cfg: Any, curve: list[Any],
          best: int, scripted_val: dict[str, float], rows: Any, short: Any, train_s: float,
          table: str) -> dict[str, Any]:
    import dataclasses
    import sys

    import stable_baselines3
    import torch

    sc, po = rows
    return {
        "model": Path(args.save).name if args.save else "fleet_dagger.zip",
        "algorithm": (f"behaviour cloning of the scripted controller, then DAgger; an SB3 "
                      f"PPO MlpPolicy 128x128 (stable-baselines3 {stable_baselines3.__version__},"
                      f" torch {torch.__version__} CPU, one thread)"),
        "observation": "one robot's fleet observation (65 floats at the defaults)",
        "env": {"factory": "mlb_nav_env.fleet.parallel_env",
                "kwargs": {"coordination": args.coordination, "layout": args.layout},
                "note": "every other argument at its default; any fleet size"},
        "training_command": "python examples/train_fleet.py " + " ".join(
            argv if argv is not None else sys.argv[1:]),
        "training": {**{k: v for k, v in dataclasses.asdict(cfg).items()
                        if k != "env_kwargs"}, "episode_minutes": args.minutes,
                     "wall_seconds": round(train_s, 1)},
        "controller": ("FleetPolicy.load: the network's turn, its speed command capped at "
                       "the scripted controller's in the same state (the shield); the "
                       "learning curve scores the network alone"),
        "checkpoint": (f"round {best} of {len(curve) - 1}: the cleanest (fewest collisions "
                       f"and deadlocks), then highest validation throughput"),
        "learning_curve": {
            "validation": (f"policy alone, {args.eval_robots} robots, {args.val_minutes:g} "
                           f"min, seeds 500..{499 + args.val_episodes}"),
            "scripted_on_validation": scripted_val,
            "rounds": [dataclasses.asdict(c) for c in curve]},
        "evaluation_command": (f"mlb-nav fleet --policy policies/"
                               f"{Path(args.save).name if args.save else 'fleet_dagger.zip'} "
                               f"--robots {args.eval_robots} --minutes {args.eval_minutes:g} "
                               f"--episodes {args.eval_episodes} --seed {args.eval_seed}"),
        "evaluation": {
            "robots": args.eval_robots, "minutes": args.eval_minutes,
            "seeds": [args.eval_seed, args.eval_seed + args.eval_episodes - 1],
            **{r.controller: {**dataclasses.asdict(r),
                              "tasks_per_robot_hour": round(r.tasks_per_robot_hour, 2),
                              "collisions_per_10_robot_hours":
                                  round(r.collisions_per_10_robot_hours, 3)}
               for r in (sc, po)},
            "throughput_of_scripted": round(po.tasks_per_robot_hour / sc.tasks_per_robot_hour,
                                            4) if sc.tasks else None,
            "table": table},
        "short_run": {"robots": 10, "minutes": 2.0, "seed": args.eval_seed,
                      "tasks": short.tasks, "robot_pairs": short.robot_pairs,
                      "collisions_shelf": short.collisions_shelf,
                      "note": "tests/mlb_nav_env/fleet/test_imitation.py replays this"},
    }


if __name__ == "__main__":
    raise SystemExit(main())
