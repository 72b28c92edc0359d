"""The thesis's planner comparison on its warehouse: every planner on Tests 1 to 3, the
table printed and one overlay PNG per test written (headless).

    python examples/planner_comparison.py
    python examples/planner_comparison.py --layouts thesis open corridors --repeats 7
"""

from __future__ import annotations

import argparse

from mlb_nav_env.jobs.bench import bench, bench_queries, markdown_report, save_overlays


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--layouts", nargs="+", default=["thesis"])
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--out", default="out/planner_comparison")
    args = p.parse_args(argv)

    report = bench(bench_queries(args.layouts), repeats=args.repeats)
    print(markdown_report(report))
    for path in save_overlays(report, args.out):
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
