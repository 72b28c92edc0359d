"""Scripted evaluation of the planners: the same seeded episodes of MLBWarehouse-v0 for
each planner, over worker processes; a table, a CSV and a plot (headless).

    python examples/evaluate_planners.py --episodes 50
    python examples/evaluate_planners.py --layout corridors --planners mlb_astar astar
"""

from __future__ import annotations

import argparse

from mlb_nav_env.jobs.evaluate import evaluate_planners, markdown_table, save_outputs


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--planners", nargs="+",
                   default=["mlb_astar", "bidirectional_astar", "astar", "dijkstra"])
    p.add_argument("--episodes", type=int, default=20)
    p.add_argument("--seed", type=int, default=1000)
    p.add_argument("--layout", default="random")
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--out", default="out/evaluate_planners")
    args = p.parse_args(argv)

    report = evaluate_planners(args.planners, episodes=args.episodes, seed=args.seed,
                               workers=args.workers, env_kwargs={"layout": args.layout})
    print(markdown_table(report))
    for path in save_outputs(report, args.out):
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
