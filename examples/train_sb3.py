"""Train a Stable-Baselines3 agent to follow the planner's waypoints, then compare it
with the scripted pure-pursuit controller (headless, CPU).

    python examples/train_sb3.py                      # PPO, 50 000 steps, 4 processes
    python examples/train_sb3.py --algo sac --timesteps 20000 --n-envs 1
    python examples/train_sb3.py --timesteps 2000 --save out/ppo_mlb.zip

A few hundred thousand steps are needed before the agent follows paths reliably; the
defaults show the pipeline in a couple of minutes.
"""

from __future__ import annotations

import argparse
import os

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")

import gymnasium as gym

import mlb_nav_env

ENV_ID = "mlb_nav_env:MLBWarehouse-v0"  # importable by subprocess workers


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--algo", choices=["ppo", "sac"], default="ppo")
    p.add_argument("--timesteps", type=int, default=50_000)
    p.add_argument("--n-envs", type=int, default=4)
    p.add_argument("--layout", default="random")
    p.add_argument("--eval-episodes", type=int, default=10)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--save", help="where to save the trained model (.zip)")
    args = p.parse_args(argv)

    from stable_baselines3 import PPO, SAC
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    env_kwargs = {"layout": args.layout}
    vec_cls = SubprocVecEnv if args.n_envs > 1 else DummyVecEnv
    venv = make_vec_env(ENV_ID, n_envs=args.n_envs, seed=args.seed, vec_env_cls=vec_cls,
                        env_kwargs=env_kwargs)
    if args.algo == "ppo":
        model = PPO("MlpPolicy", venv, n_steps=max(64, min(1024, args.timesteps // args.n_envs)),
                    batch_size=64, seed=args.seed, device="cpu", verbose=0)
    else:
        model = SAC("MlpPolicy", venv, learning_starts=min(1000, args.timesteps // 2),
                    seed=args.seed, device="cpu", verbose=0)
    model.learn(total_timesteps=args.timesteps, progress_bar=False)
    venv.close()
    if args.save:
        model.save(args.save)
        print(f"saved {args.save}")

    env = gym.make(ENV_ID, **env_kwargs)
    seeds = range(10_000, 10_000 + args.eval_episodes)  # unseen start/goal pairs

    def agent(obs):
        return model.predict(obs, deterministic=True)[0]

    for name, policy in ((args.algo.upper(), agent),
                         ("pure pursuit", mlb_nav_env.PurePursuit.for_env(env))):
        ev = mlb_nav_env.evaluate(env, policy, seeds)
        print(f"{name:>12s}: success {ev.success_rate:6.1%}  collisions {ev.collision_rate:6.1%}  "
              f"mean return {ev.mean_return:8.2f}  mean steps {ev.mean_steps:6.0f}")
    env.close()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
