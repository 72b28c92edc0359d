"""Parameter-shared PPO for the fleet: one policy drives every robot along its coordinated
waypoints (SB3 through SuperSuit's ``pettingzoo_env_to_vec_env_v1`` and
``concat_vec_envs_v1``: each robot is one entry of the vector env), then a comparison
with the scripted controller on the same seeded episodes (headless, CPU, one torch thread).

    python examples/train_fleet.py --timesteps 200000        # tens of minutes on 2 cores
    python examples/train_fleet.py --timesteps 2048 --robots 2 --minutes 0.5

Writes ``<out>/fleet_ppo.zip``, ``<out>/curve.csv`` (robot-steps, mean episode return per
robot, tasks per robot-hour of the finished episodes) and ``<out>/curve.png``.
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
    p.add_argument("--timesteps", type=int, default=200_000, help="robot-steps of training")
    p.add_argument("--robots", type=int, default=6)
    p.add_argument("--coordination", default="mapf")
    p.add_argument("--minutes", type=float, default=2.0, help="simulated minutes per episode")
    p.add_argument("--n-envs", type=int, default=1, help="fleets stepped side by side")
    p.add_argument("--layout", default="thesis")
    p.add_argument("--eval-episodes", type=int, default=3)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", default="out/train_fleet")
    args = p.parse_args(argv)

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


if __name__ == "__main__":
    raise SystemExit(main())
