"""RLlib PPO on ``MLBWarehouse-v0``, the dynamic env or the fleet (multi-agent, shared).

Needs Ray with RLlib, which pins its own gymnasium: install it in a venv of its own
(``make test-rllib`` builds ``.venv-rllib``; see docs/ray.md)::

    RAY_AUTH_MODE=disabled .venv-rllib/bin/python examples/train_rllib.py \\
        --iterations 5 --num-env-runners 1 --num-envs-per-env-runner 2

``--num-env-runners 0`` samples in the driver process; ``--address auto`` joins a
running cluster (``ray start --head``) instead of starting a local Ray. Each iteration
prints the env steps, the sampling throughput, the mean return and the success rate.

``--fleet`` trains the fleet (``mlb_nav_env.fleet.parallel_env``, through RLlib's
``ParallelPettingZooEnv``) multi-agent: one agent per robot, every robot mapped to one
shared policy (parameter sharing); each iteration prints the env and robot steps, the
mean return per robot and the tasks delivered per episode::

    RAY_AUTH_MODE=disabled .venv-rllib/bin/python examples/train_rllib.py --fleet \
        --robots 4 --coordination mapf --minutes 1 --iterations 5
"""

from __future__ import annotations

import argparse
import json
import os
import time


def build_config(args: argparse.Namespace):
    from ray.rllib.algorithms.ppo import PPOConfig

    from mlb_nav_env.rllib import SuccessMetrics  # registers the plain ids on import

    model = {"fcnet_hiddens": list(args.net), "fcnet_activation": "tanh"}
    if args.fleet:
        return _fleet(PPOConfig(), args, model)
    env_config = {"layout": args.layout or "random"}
    if args.max_episode_steps is not None:
        env_config["max_episode_steps"] = args.max_episode_steps
    return _common(
        PPOConfig()
        .environment(args.env, env_config=env_config)
        .rl_module(model_config=model)
        .callbacks(SuccessMetrics), args)


def _fleet(config, args: argparse.Namespace, model: dict):
    """Multi-agent PPO on the fleet: every robot is an agent, all map to one policy."""
    from ray.rllib.core.rl_module.multi_rl_module import MultiRLModuleSpec
    from ray.rllib.core.rl_module.rl_module import RLModuleSpec

    from mlb_nav_env.rllib import FLEET_ID, SHARED_POLICY, FleetMetrics, shared_policy

    env_config = {"robots": args.robots, "coordination": args.coordination,
                  "time_limit": args.minutes * 60.0, "layout": args.layout or "thesis"}
    return _common(
        config.environment(FLEET_ID, env_config=env_config)
        .multi_agent(policies={SHARED_POLICY}, policy_mapping_fn=shared_policy)
        .rl_module(rl_module_spec=MultiRLModuleSpec(
            rl_module_specs={SHARED_POLICY: RLModuleSpec(model_config=model)}))
        .callbacks(FleetMetrics), args)


def _common(config, args: argparse.Namespace):
    """The settings both modes share: runners, learner, PPO's hyperparameters, seed."""
    return (
        config
        .framework("torch")
        .env_runners(num_env_runners=args.num_env_runners,
                     num_envs_per_env_runner=args.num_envs_per_env_runner,
                     rollout_fragment_length="auto", num_cpus_per_env_runner=1,
                     # wait for the runners: RLlib's default (60 s) drops a runner's
                     # samples when it is slower, which a loaded machine or the fleet
                     # (one episode takes minutes) makes an iteration with no samples
                     sample_timeout_s=None)
        .learners(num_learners=0)
        .training(train_batch_size_per_learner=args.train_batch_size,
                  minibatch_size=args.minibatch_size, num_epochs=args.epochs, lr=3e-4,
                  gamma=0.99, lambda_=0.95, clip_param=0.2)
        .debugging(seed=args.seed)
    )


def _row(res: dict, i: int, dt: float, before: int, args: argparse.Namespace) -> dict:
    """The figures of one iteration's result."""
    runners = res.get("env_runners", {})
    steps = int(res.get("num_env_steps_sampled_lifetime",
                        runners.get("num_env_steps_sampled_lifetime", 0)))
    row = {"iteration": i, "env_steps": steps, "seconds": dt,
           "steps_per_s": (steps - before) / dt,
           "episode_return_mean": runners.get("episode_return_mean")}
    if not args.fleet:
        return {**row, "is_success": runners.get("is_success")}
    from mlb_nav_env.rllib import FLEET_METRICS

    agent_steps = runners.get("num_agent_steps_sampled_lifetime", {})
    per_module = runners.get("num_module_steps_sampled_lifetime", {})
    ret = row["episode_return_mean"]
    return {**row, "robot_steps": int(sum(agent_steps.values())),
            "agent_steps": {str(k): int(v) for k, v in agent_steps.items()},
            "module_steps": {str(k): int(v) for k, v in per_module.items()},
            "modules": sorted(k for k in res.get("learners", {}) if k != "__all_modules__"),
            "return_per_robot": None if ret is None else ret / args.robots,
            **{name: runners.get(name) for name in FLEET_METRICS}}


def _line(row: dict, args: argparse.Namespace) -> str:
    def num(x, fmt: str) -> str:
        return "-" if x is None else format(x, fmt)

    if args.fleet:
        return (f"| {row['iteration']} | {row['env_steps']:,} | {row['robot_steps']:,} | "
                f"{row['steps_per_s']:.0f} | {num(row['return_per_robot'], '.2f')} | "
                f"{num(row['tasks'], '.2f')} | {num(row['robot_contacts'], '.2f')} |")
    return (f"| {row['iteration']} | {row['env_steps']:,} | {row['steps_per_s']:.0f} | "
            f"{num(row['episode_return_mean'], '.2f')} | {num(row['is_success'], '.1%')} |")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--env", default="MLBWarehouse-v0",
                    choices=["MLBWarehouse-v0", "MLBWarehouseDynamic-v0"])
    ap.add_argument("--layout", default=None,
                    help="the layout (default: random; with --fleet, thesis)")
    ap.add_argument("--fleet", action="store_true",
                    help="train the fleet, multi-agent, one policy shared by the robots")
    ap.add_argument("--robots", type=int, default=4, help="with --fleet (default 4)")
    ap.add_argument("--coordination", default="mapf",
                    help="with --fleet: none, reactive or mapf (default mapf)")
    ap.add_argument("--minutes", type=float, default=1.0,
                    help="with --fleet: simulated minutes per episode (default 1)")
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
    if min(args.iterations, args.num_envs_per_env_runner, args.threads, args.robots) < 1 \
            or args.num_env_runners < 0 or not args.minutes > 0:
        ap.error("--iterations, --num-envs-per-env-runner, --threads and --robots must be "
                 ">= 1, --num-env-runners >= 0, --minutes > 0")
    if args.fleet and args.num_envs_per_env_runner != 1:
        ap.error("--fleet samples one fleet per env runner (--num-envs-per-env-runner 1); "
                 "add runners instead")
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
        if args.fleet:
            print("| iteration | env steps | robot-steps | env steps/s (iteration) | "
                  "mean return per robot | tasks / episode | robot contacts / episode |")
            print("|---|---|---|---|---|---|---|")
        else:
            print("| iteration | env steps | steps/s (iteration) | mean return | success |")
            print("|---|---|---|---|---|")
        for i in range(1, args.iterations + 1):
            t0 = time.perf_counter()
            res = algo.train()
            dt = time.perf_counter() - t0
            row = _row(res, i, dt, rows[-1]["env_steps"] if rows else 0, args)
            rows.append(row)
            print(_line(row, args), flush=True)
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
