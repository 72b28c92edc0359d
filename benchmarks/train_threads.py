"""Why ``mlb-nav train`` uses one torch thread: SB3 PPO steps/s with 1 and 2 torch threads.

Run ``python -m benchmarks.train_threads``. One process, one in-process env
(``DummyVecEnv``), the settings of ``mlb-nav train`` (2048 steps per update in 4 x 512
there, here 1 x 2048; minibatches of 256, 10 epochs, 128 x 128 MLPs); the thread counts
alternate over ``--repeats`` rounds after a warm-up, and the table gives the medians.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from benchmarks._report import markdown


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=4096, help="env steps per timed run")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    args = ap.parse_args(argv)
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_util import make_vec_env

    venv = make_vec_env("mlb_nav_env:MLBWarehouse-v0", n_envs=1, seed=0)
    model = PPO("MlpPolicy", venv, n_steps=2048, batch_size=256, n_epochs=10,
                policy_kwargs={"net_arch": [128, 128]}, seed=0, device="cpu")
    model.learn(2048)  # warm-up: JIT, scene caches
    rates: dict[int, list[float]] = {t: [] for t in args.threads}
    for _ in range(args.repeats):
        for t in args.threads:
            torch.set_num_threads(t)
            t0 = time.perf_counter()
            model.learn(args.steps, reset_num_timesteps=False)
            rates[t].append(args.steps / (time.perf_counter() - t0))
    venv.close()
    base = float(np.median(rates[args.threads[0]]))
    rows = [[str(t), f"{np.median(r):,.0f}", f"{np.median(r) / base:.2f}x",
             " / ".join(f"{v:,.0f}" for v in r)] for t, r in rates.items()]
    print(markdown(["torch threads", "PPO steps/s (median)", f"vs {args.threads[0]} thread",
                    "each run"], rows))
    print(f"\n{args.repeats} rounds of {args.steps} steps, {os.cpu_count()} CPUs, load "
          f"{os.getloadavg()[0]:.1f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
