"""Scripted evaluation: the shipped pure-pursuit controller drives seeded episodes of
MLBWarehouse-v0 and the success rate is printed (headless).

    python examples/scripted_controller.py --episodes 50
    python examples/scripted_controller.py --layout thesis --query long --gif out/long.gif
    python examples/scripted_controller.py --planner astar --episodes 20
"""

from __future__ import annotations

import argparse
import os

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")  # headless pygame
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")

import gymnasium as gym

import mlb_nav_env


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--layout", default="random", help="thesis, open, corridors, random, or a YAML")
    p.add_argument("--planner", default="mlb_astar")
    p.add_argument("--episodes", type=int, default=20)
    p.add_argument("--seed", type=int, default=0, help="seed of the first episode")
    p.add_argument("--query", help="a named query of the layout (long, medium, short)")
    p.add_argument("--gif", help="record the first episode to this GIF")
    p.add_argument("--snapshot", help="save one frame of the first episode to this PNG")
    p.add_argument("--snapshot-step", type=int, default=120)
    args = p.parse_args(argv)

    record = bool(args.gif or args.snapshot)
    env = gym.make(mlb_nav_env.ENV_ID, layout=args.layout, planner=args.planner,
                   render_mode="rgb_array" if record else None)
    policy = mlb_nav_env.PurePursuit.for_env(env)
    options = {"query": args.query} if args.query else None
    episodes = []
    for i in range(args.episodes):
        first = i == 0 and record
        ep = mlb_nav_env.rollout(env, policy, seed=args.seed + i, options=options, record=first,
                                 frame_every=1 if args.snapshot else 2)
        episodes.append(ep)
        outcome = "goal" if ep.success else ("collision" if ep.collision else "time limit")
        print(f"episode {i:3d}  {ep.layout:10s}  path {ep.path_length:5.1f} m  "
              f"planned in {ep.planning_time * 1e3:6.2f} ms  {ep.steps:4d} steps  "
              f"return {ep.episode_return:7.2f}  {outcome}")
        if first and args.gif:
            mlb_nav_env.save_frames(ep.frames, args.gif, fps=env.metadata["render_fps"] / 2)
            print(f"saved {args.gif}")
        if first and args.snapshot:
            frame = ep.frames[min(args.snapshot_step, len(ep.frames) - 1)]
            mlb_nav_env.save_frames([frame], args.snapshot)
            print(f"saved {args.snapshot}")
    env.close()
    summary = mlb_nav_env.Evaluation(tuple(episodes))
    print(f"\n{args.planner} on {args.layout}: success {summary.success_rate:.1%}, "
          f"collisions {summary.collision_rate:.1%}, mean return {summary.mean_return:.2f}, "
          f"mean steps {summary.mean_steps:.0f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
