"""RLlib PPO on ``MLBWarehouse-v0`` (or the dynamic env), with ``is_success`` logged.

Needs Ray with RLlib, which pins its own gymnasium: install it in a venv of its own
(``make test-rllib`` builds ``.venv-rllib``; see docs/ray.md)::

    RAY_AUTH_MODE=disabled .venv-rllib/bin/python examples/train_rllib.py \\
        --iterations 5 --num-env-runners 1 --num-envs-per-env-runner 2

``--num-env-runners 0`` samples in the driver process; ``--address auto`` joins a
running cluster (``ray start --head``) instead of starting a local Ray. Each iteration
prints the env steps, the sampling throughput, the mean return and the success rate.
"""

from __future__ import annotations

import argparse
import json
import os
import time


def build_config(args: argparse.Namespace):
    from ray.rllib.algorithms.ppo import PPOConfig

    from mlb_nav_env.rllib import SuccessMetrics  # registers the plain ids on import

    env_config = {"layout": args.layout}
    if args.max_episode_steps is not None:
        env_config["max_episode_steps"] = args.max_episode_steps
    return (
        PPOConfig()
        .environment(args.env, env_config=env_config)
        .framework("torch")
        .env_runners(num_env_runners=args.num_env_runners,
                     num_envs_per_env_runner=args.num_envs_per_env_runner,
                     rollout_fragment_length="auto", num_cpus_per_env_runner=1)
        .learners(num_learners=0)
        .training(train_batch_size_per_learner=args.train_batch_size,
                  minibatch_size=args.minibatch_size, num_epochs=args.epochs, lr=3e-4,
                  gamma=0.99, lambda_=0.95, clip_param=0.2)
        .rl_module(model_config={"fcnet_hiddens": list(args.net),
                                 "fcnet_activation": "tanh"})
        .callbacks(SuccessMetrics)
        .debugging(seed=args.seed)
    )


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--env", default="MLBWarehouse-v0",
                    choices=["MLBWarehouse-v0", "MLBWarehouseDynamic-v0"])
    ap.add_argument("--layout", default="random")
    ap.add_argument("--max-episode-steps", type=int, default=None,
                    help="the time limit [steps] (default: the env's 2000)")
    ap.add_argument("--iterations", type=int, default=10)
    ap.add_argument("--num-env-runners", type=int, default=1)
    ap.add_argument("--num-envs-per-env-runner", type=int, default=1)
    ap.add_argument("--train-batch-size", type=int, default=2048)
    ap.add_argument("--minibatch-size", type=int, default=256)
    ap.add_argument("--epochs", type=int, default=10)
    ap.add_argument("--net", type=int, nargs="+", default=[128, 128])
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--threads", type=int, default=1,
                    help="torch threads per process (default 1: fastest for small MLPs)")
    ap.add_argument("--address", default=None, help="a Ray cluster (e.g. auto)")
    ap.add_argument("--num-cpus", type=int, default=None,
                    help="CPUs of the local Ray (default: all)")
    ap.add_argument("--out", default=None, help="save the final checkpoint here")
    ap.add_argument("--json", default=None, help="write the per-iteration figures here")
    args = ap.parse_args(argv)
    if min(args.iterations, args.num_envs_per_env_runner, args.threads) < 1 or \
            args.num_env_runners < 0:
        ap.error("--iterations, --num-envs-per-env-runner and --threads must be >= 1, "
                 "--num-env-runners >= 0")
    try:
        import ray.rllib
    except ImportError as e:
        ap.exit(2, f"train_rllib.py needs Ray with RLlib ({e}). RLlib pins its own gymnasium: "
                   "install it in a venv of its own (make install-rllib), then run "
                   ".venv-rllib/bin/python examples/train_rllib.py\n")
    os.environ.setdefault("RAY_AUTH_MODE", "disabled")
    # every process (driver, runners) inherits these: one torch / BLAS thread each
    for var in ("OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, str(args.threads))
    import ray
    import torch

    torch.set_num_threads(args.threads)
    ray.init(address=args.address, num_cpus=None if args.address else args.num_cpus,
             include_dashboard=False, logging_level="ERROR",
             runtime_env={"env_vars": {"OMP_NUM_THREADS": str(args.threads),
                                       "RAY_AUTH_MODE": os.environ["RAY_AUTH_MODE"]}})
    algo = build_config(args).build_algo()
    rows = []
    try:
        print("| iteration | env steps | steps/s (iteration) | mean return | success |")
        print("|---|---|---|---|---|")
        for i in range(1, args.iterations + 1):
            t0 = time.perf_counter()
            res = algo.train()
            dt = time.perf_counter() - t0
            runners = res.get("env_runners", {})
            steps = int(res.get("num_env_steps_sampled_lifetime",
                                runners.get("num_env_steps_sampled_lifetime", 0)))
            done = steps - (rows[-1]["env_steps"] if rows else 0)
            row = {"iteration": i, "env_steps": steps, "seconds": dt,
                   "steps_per_s": done / dt,
                   "episode_return_mean": runners.get("episode_return_mean"),
                   "is_success": runners.get("is_success")}
            rows.append(row)
            ret, ok = row["episode_return_mean"], row["is_success"]
            print(f"| {i} | {steps:,} | {row['steps_per_s']:.0f} | "
                  f"{'-' if ret is None else f'{ret:.2f}'} | "
                  f"{'-' if ok is None else f'{ok:.1%}'} |", flush=True)
        if args.out:
            print(f"wrote {algo.save_to_path(os.path.abspath(args.out))}")
    finally:
        algo.stop()
        ray.shutdown()
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"args": vars(args), "iterations": rows}, f, indent=1)
        print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
