"""The dynamic, partially known warehouse: the scripted controller with replanning among
moving people and forklifts, pallets found on the way; prints what the navigation stack
did and saves a frame (headless).

    python examples/dynamic_warehouse.py
    python examples/dynamic_warehouse.py --agents 20 --knowledge partial --planner dstar_lite
    python examples/dynamic_warehouse.py --layout thesis --snapshot docs/img/dynamic_env.png
"""

from __future__ import annotations

import argparse
import os

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")  # headless pygame
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")

import gymnasium as gym
import numpy as np

import mlb_nav_env
import planners


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--layout", default="thesis")
    p.add_argument("--agents", type=int, default=10)
    p.add_argument("--knowledge", default="partial", choices=("full", "static_only", "partial"))
    p.add_argument("--planner", default="mlb_astar", choices=planners.planner_names())
    p.add_argument("--no-replanning", action="store_true")
    p.add_argument("--episodes", type=int, default=5)
    p.add_argument("--snapshot", help="save a frame of the first episode to this PNG")
    p.add_argument("--snapshot-step", type=int, default=250)
    args = p.parse_args(argv)

    env = gym.make(mlb_nav_env.DYNAMIC_ENV_ID, layout=args.layout,
                   dynamic_obstacles=args.agents, map_knowledge=args.knowledge,
                   planner=args.planner, replanning=not args.no_replanning,
                   render_mode="rgb_array" if args.snapshot else None)
    policy = mlb_nav_env.PurePursuit.for_env(env)
    nav = env.unwrapped.navigator
    for seed in range(args.episodes):
        obs, info = env.reset(seed=seed)
        steps = 0
        while True:
            obs, _, terminated, truncated, info = env.step(policy(obs))
            steps += 1
            if args.snapshot and seed == 0 and steps == args.snapshot_step:
                mlb_nav_env.save_frames([env.render()], args.snapshot)
            if terminated or truncated:
                break
        st = nav.stats
        ms = np.array(st.times) * 1e3
        end = ("goal" if info["is_success"] else
               "collision with an agent" if info["collided_with_agent"] else
               "collision" if info["collision"] else "time limit")
        print(f"seed {seed}: {end} after {steps * env.unwrapped.config.dt:.1f} s; "
              f"{st.replans} replans ({st.blocked} for a blocked path, {st.failed} found no "
              f"path), replanning median {np.median(ms) if len(ms) else 0:.2f} ms")
    if args.snapshot:
        print(f"wrote {args.snapshot}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
