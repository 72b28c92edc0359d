"""Train PPO on MLBWarehouse-v0 with SubprocVecEnv workers and an EvalCallback that keeps
the best checkpoint, then evaluate it against the scripted controller on the same seeded
episodes (headless, CPU; needs stable-baselines3).

    python examples/train_ppo.py --timesteps 300000          # a few minutes on 2 cores
    python examples/train_ppo.py --timesteps 4096 --n-envs 2 --eval-freq 2048
"""

from __future__ import annotations

import argparse

from mlb_nav_env.jobs.evaluate import evaluate_planners, markdown_table
from mlb_nav_env.jobs.train import TrainConfig, train


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--timesteps", type=int, default=300_000)
    p.add_argument("--n-envs", type=int, default=4)
    p.add_argument("--eval-freq", type=int, default=50_000)
    p.add_argument("--eval-episodes", type=int, default=20)
    p.add_argument("--episodes", type=int, default=20, help="final evaluation episodes")
    p.add_argument("--layout", default="random")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", default="out/train_ppo")
    args = p.parse_args(argv)

    cfg = TrainConfig(timesteps=args.timesteps, n_envs=args.n_envs, seed=args.seed,
                      eval_freq=args.eval_freq, eval_episodes=args.eval_episodes,
                      env_kwargs={"layout": args.layout})
    result = train(cfg, args.out)
    print(f"trained in {result.seconds:.0f} s; best evaluation success "
          f"{result.best_success_rate:.0%}; model {result.model}")
    report = evaluate_planners(["mlb_astar"], episodes=args.episodes, policy=str(result.model),
                               env_kwargs={"layout": args.layout})
    print(markdown_table(report))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
