"""PPO training throughput: RLlib with 0, 1 and 2 env runners against Stable-Baselines3,
under the same settings, on ``MLBWarehouse-v0``.

Run it in the RLlib venv (``make test-rllib`` builds it; RLlib pins its own gymnasium)::

    RAY_AUTH_MODE=disabled .venv-rllib/bin/python -m benchmarks.rl_throughput

Same settings everywhere: 2048 env steps per update, minibatches of 256, 10 epochs,
128 x 128 tanh MLPs for the policy and the value function, one torch thread per process,
layout ``random``. SB3 runs 1 env in process (``DummyVecEnv``, like RLlib's 0 runners) and
2 envs in ``SubprocVecEnv`` workers (like 2 runners); RLlib also runs 1 runner with 4
envs (its forward passes batched over them). The figure is env steps per second
of whole PPO iterations (sampling and learning), over ``--iterations`` iterations after
one warm-up iteration (JIT compilation, scene caches, process start-up).
"""

from __future__ import annotations

import argparse
import os
import time

from benchmarks._report import markdown

BATCH, MINIBATCH, EPOCHS, NET = 2048, 256, 10, [128, 128]


def rllib_rate(runners: int, iterations: int, layout: str, envs: int = 1) -> float:
    from ray.rllib.algorithms.ppo import PPOConfig

    from mlb_nav_env.rllib import SuccessMetrics

    cfg = (PPOConfig().environment("MLBWarehouse-v0", env_config={"layout": layout})
           .framework("torch")
           .env_runners(num_env_runners=runners, num_envs_per_env_runner=envs,
                        rollout_fragment_length="auto")
           .learners(num_learners=0)
           .training(train_batch_size_per_learner=BATCH, minibatch_size=MINIBATCH,
                     num_epochs=EPOCHS, lr=3e-4, gamma=0.99, lambda_=0.95, clip_param=0.2)
           .rl_module(model_config={"fcnet_hiddens": NET, "fcnet_activation": "tanh"})
           .callbacks(SuccessMetrics).debugging(seed=0))
    algo = cfg.build_algo()
    try:
        first = algo.train()
        s0 = first["num_env_steps_sampled_lifetime"]
        t0 = time.perf_counter()
        for _ in range(iterations):
            res = algo.train()
        return (res["num_env_steps_sampled_lifetime"] - s0) / (time.perf_counter() - t0)
    finally:
        algo.stop()


def sb3_rate(n_envs: int, iterations: int, layout: str) -> float:
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    venv = make_vec_env("mlb_nav_env:MLBWarehouse-v0", n_envs=n_envs, seed=0,
                        env_kwargs={"layout": layout},
                        vec_env_cls=SubprocVecEnv if n_envs > 1 else DummyVecEnv)
    model = PPO("MlpPolicy", venv, n_steps=BATCH // n_envs, batch_size=MINIBATCH,
                n_epochs=EPOCHS, policy_kwargs={"net_arch": NET}, seed=0, device="cpu")
    try:
        model.learn(BATCH)  # warm-up iteration
        t0 = time.perf_counter()
        model.learn(BATCH * iterations, reset_num_timesteps=False)
        return BATCH * iterations / (time.perf_counter() - t0)
    finally:
        venv.close()


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--iterations", type=int, default=4)
    ap.add_argument("--layout", default="random")
    ap.add_argument("--num-cpus", type=int, default=os.cpu_count() or 2)
    args = ap.parse_args(argv)
    os.environ.setdefault("RAY_AUTH_MODE", "disabled")
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    import ray
    import torch

    torch.set_num_threads(1)
    ray.init(num_cpus=args.num_cpus, include_dashboard=False, logging_level="ERROR",
             runtime_env={"env_vars": {"OMP_NUM_THREADS": "1"}})
    rows = []
    try:
        for runners, envs in ((0, 1), (1, 1), (2, 1), (1, 4)):
            rate = rllib_rate(runners, args.iterations, args.layout, envs)
            rows.append([f"RLlib PPO, {runners} env runner(s) x {envs} env(s)", f"{rate:,.0f}"])
            print(rows[-1], flush=True)
    finally:
        ray.shutdown()
    for n in (1, 2):
        rate = sb3_rate(n, args.iterations, args.layout)
        kind = "in process" if n == 1 else "SubprocVecEnv"
        rows.append([f"SB3 PPO, {n} env(s) ({kind})", f"{rate:,.0f}"])
        print(rows[-1], flush=True)
    print()
    print(markdown(["trainer", "env steps / s"], rows))
    print(f"\n{args.iterations} iterations of {BATCH} steps after one warm-up, "
          f"{os.cpu_count()} CPUs, load {os.getloadavg()[0]:.1f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
