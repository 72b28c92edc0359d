"""A learned policy for ``MLBWarehouseDynamic-v0`` (issue 16, section 4): behaviour cloning
of the scripted controller with noise on its driven actions, then DAgger rounds
(:mod:`mlb_nav_env.dynamic_imitation`), headless, CPU, one torch thread. After every fit
the shielded policy alone drives the validation seeds (900000 ..); the best round is kept
(most successes, then fewest collisions, then the shortest mean time to goal).

    nice -n 10 python examples/train_dynamic.py --out out/dyn_dagger \\
        --save policies/dagger_dynamic_partial.zip --card policies/dagger_dynamic_partial.json
    python examples/train_dynamic.py --bc-episodes 2 --rounds 1 --episodes-per-round 1 \\
        --validation 1 --out out/dyn_smoke                       # a smoke run, ~30 s

Writes ``<out>/dagger_dynamic.zip`` (the kept round), ``<out>/round_<k>.zip`` (every
round), ``<out>/curve.csv`` (one row per round: data, loss, training rollouts, validation)
and, with ``--card``, the policy's card (the env, the command, the curve, wall and CPU
time); ``--save`` copies the kept model there.
"""

from __future__ import annotations

import argparse
import csv
import json
import shutil
import sys
import time
from pathlib import Path
from typing import Any


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--knowledge", default="partial", help="map_knowledge (default partial)")
    p.add_argument("--agents", type=int, default=10, help="dynamic_obstacles (default 10)")
    p.add_argument("--bc-episodes", type=int, default=60)
    p.add_argument("--rounds", type=int, default=4)
    p.add_argument("--episodes-per-round", type=int, default=30)
    p.add_argument("--noise", type=float, default=0.3)
    p.add_argument("--beta", type=float, default=0.25)
    p.add_argument("--epochs", type=int, default=10)
    p.add_argument("--learning-rate", type=float, default=1e-3)
    p.add_argument("--no-shield", action="store_true",
                   help="drive the policy without the safety check")
    p.add_argument("--shield-margin", type=float, default=0.05,
                   help=("[m] the shield's margin written to the card, used when the policy "
                         "is deployed (training and validation drive with the scripted "
                         "controller's 0.05 m)"))
    p.add_argument("--validation", type=int, default=30,
                   help="validation episodes (seeds 900000 ..) after each fit")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", default="out/dyn_dagger")
    p.add_argument("--save", default=None, help="copy the kept model to this path")
    p.add_argument("--card", default=None, help="write the policy's card (JSON) here")
    args = p.parse_args(argv)

    import os

    os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
    os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
    import torch

    torch.set_num_threads(1)
    from mlb_nav_env.dynamic_imitation import DaggerConfig, dagger

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    env_kwargs = {"map_knowledge": args.knowledge, "dynamic_obstacles": args.agents}
    cfg = DaggerConfig(env_kwargs=env_kwargs, bc_episodes=args.bc_episodes,
                       rounds=args.rounds, episodes_per_round=args.episodes_per_round,
                       noise=args.noise, beta=args.beta, epochs=args.epochs,
                       learning_rate=args.learning_rate, shield=not args.no_shield,
                       validation_seeds=tuple(range(900_000, 900_000 + args.validation)),
                       seed=args.seed)

    def keep(point: Any, model: Any) -> None:
        model.save(out / f"round_{point.round}.zip")
        v = point.validation
        print(f"round {point.round}: {point.samples} samples, loss {point.loss:.4f}, "
              f"validation {v.get('successes')}/{v.get('episodes')} ok, "
              f"{v.get('collisions')} collisions, {v.get('timeouts')} time-outs, "
              f"{v.get('mean_time_to_goal', float('nan')):.1f} s; "
              f"{point.wall_seconds:.0f} s wall, {point.cpu_seconds:.0f} s CPU", flush=True)

    t0, c0 = time.perf_counter(), time.process_time()
    scripted = _scripted(cfg)
    print(f"scripted on the validation seeds: {scripted}", flush=True)
    _, curve = dagger(cfg, on_round=keep)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    best = max(curve, key=lambda r: (r.validation.get("successes", 0),
                                     -r.validation.get("collisions", 0),
                                     -r.validation.get("mean_time_to_goal", 0.0)))
    kept = out / "dagger_dynamic.zip"
    shutil.copyfile(out / f"round_{best.round}.zip", kept)
    rows = [[r.round, r.episodes, r.samples, f"{r.loss:.5f}", r.beta,
             f"{r.rollout_success:.3f}", r.rollout_collisions,
             r.validation.get("episodes", 0), r.validation.get("successes", 0),
             r.validation.get("collisions", 0), r.validation.get("timeouts", 0),
             f"{r.validation.get('mean_time_to_goal', float('nan')):.2f}",
             f"{r.wall_seconds:.1f}", f"{r.cpu_seconds:.1f}"] for r in curve]
    header = ["round", "episodes", "samples", "loss", "beta", "rollout_success",
              "rollout_collisions", "val_episodes", "val_successes", "val_collisions",
              "val_timeouts", "val_time_to_goal_s", "wall_s", "cpu_s"]
    with (out / "curve.csv").open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        w.writerows(rows)
    print(f"kept round {best.round}; {wall:.0f} s wall, {cpu:.0f} s CPU")
    print(f"wrote {kept}\nwrote {out / 'curve.csv'}")
    if args.save:
        Path(args.save).parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(kept, args.save)
        print(f"wrote {args.save}")
    if args.card:
        import stable_baselines3

        card = {
            "model": Path(args.save or kept).name,
            "algorithm": ("behaviour cloning of the scripted controller (DART noise), then "
                          "DAgger; an SB3 PPO MlpPolicy 128x128 (stable-baselines3 "
                          f"{stable_baselines3.__version__}, torch {torch.__version__} CPU, "
                          "one thread)"),
            "env": {"id": "MLBWarehouseDynamic-v0", "kwargs": env_kwargs,
                    "note": "every other argument at the dynamic env's defaults"},
            "loader": "mlb_nav_env.dynamic_imitation:load_for_eval",
            "shield": cfg.shield,
            "shield_margin": args.shield_margin,
            "training_command": "python examples/train_dynamic.py " + " ".join(
                sys.argv[1:] if argv is None else argv),
            "training": {**{k: v for k, v in vars(args).items()
                            if k not in ("out", "save", "card", "shield_margin")},
                         "wall_seconds": round(wall, 1), "cpu_seconds": round(cpu, 1)},
            "checkpoint": (f"round {best.round} of {len(curve) - 1}: most validation "
                           "successes, then fewest collisions, then shortest time to goal"),
            "learning_curve": {"validation": f"the shielded policy alone, seeds 900000.."
                                             f"{900_000 + args.validation - 1}",
                               "scripted_on_validation": scripted,
                               "header": header, "rows": rows},
        }
        Path(args.card).write_text(json.dumps(card, indent=2) + "\n")
        print(f"wrote {args.card}")
    return 0


def _scripted(cfg: Any) -> dict[str, Any]:
    """The scripted controller's figures on the validation seeds (the curve's reference)."""
    import gymnasium as gym

    import mlb_nav_env
    from mlb_nav_env.dynamic_imitation import score

    if not cfg.validation_seeds:
        return {}
    env = gym.make("MLBWarehouseDynamic-v0", **cfg.env_kwargs)
    try:
        return score(env, mlb_nav_env.PurePursuit.for_env(env), cfg.validation_seeds,
                     progress=True, desc="scripted validation").as_dict()
    finally:
        env.close()


if __name__ == "__main__":
    sys.exit(main())
