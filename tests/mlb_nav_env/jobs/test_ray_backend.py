"""--backend ray (issue 17): the same records as the local pool, seed by seed, for
mlb-nav eval, mlb-nav bench, benchmarks.dynamic and benchmarks.fleet; a killed worker's
task is retried.

One local Ray (``ray.init(num_cpus=2)``) for the whole module."""

from __future__ import annotations

import csv
import math
import os
import sys
from dataclasses import asdict

import pytest

# a private local cluster: no auth token (Ray reads this when it is imported; 2.61 turns
# token authentication on by default)
os.environ.setdefault("RAY_AUTH_MODE", "disabled")
ray = pytest.importorskip("ray")

from mlb_nav_env.cli import main  # noqa: E402
from mlb_nav_env.jobs import bench as bench_job  # noqa: E402
from mlb_nav_env.jobs._backends import init_ray, run_tasks  # noqa: E402
from mlb_nav_env.jobs.evaluate import evaluate_planners, save_outputs  # noqa: E402

#: Wall-clock columns: the only ones allowed to differ between two runs.
CLOCK = {"planning_time", "replan_times"}


@pytest.fixture(scope="module", autouse=True)
def local_ray():
    # _die_once below goes to the workers by value (they cannot import this file)
    ray.cloudpickle.register_pickle_by_value(sys.modules[__name__])
    init_ray(None, 2)
    yield
    ray.shutdown()


def _rows(path) -> list[dict[str, str]]:
    with path.open() as f:
        return [{k: v for k, v in r.items() if k not in CLOCK} for r in csv.DictReader(f)]


def test_eval_csv_is_the_same_on_ray_as_on_the_local_pool(tmp_path, capsys):
    kw = {"layout": "open"}
    local = evaluate_planners(["mlb_astar", "astar"], episodes=3, seed=7, env_kwargs=kw)
    save_outputs(local, tmp_path / "local")
    assert main(["eval", "--backend", "ray", "--planners", "mlb_astar", "astar",
                 "--episodes", "3", "--seed", "7", "--layout", "open", "--workers", "2",
                 "--out", str(tmp_path / "ray")]) == 0
    a, b = _rows(tmp_path / "local" / "eval.csv"), _rows(tmp_path / "ray" / "eval.csv")
    assert len(a) == 6 and a == b
    assert {r["success"] for r in a} == {"True"}


def test_dynamic_study_cells_are_the_same_on_ray(tmp_path):
    from benchmarks import dynamic

    args = ((3,), ("static_only",), ("no replanning", "mlb_astar"), 2,
            {"layout": "open", "resolution": 0.1})
    local = dynamic.run(*args, workers=1)
    remote = dynamic.run(*args, workers=2, backend="ray")

    def strip(cells):
        return [{k: v for k, v in asdict(c).items() if k != "replan_seconds"} for c in cells]

    assert strip(local) == strip(remote)
    assert [c.episodes for c in remote] == [2, 2]


def test_bench_paths_are_the_same_on_ray():
    queries = bench_job.bench_queries(["open"], resolution=0.1)
    local = bench_job.bench(queries, repeats=1)
    remote = bench_job.bench(queries, repeats=1, backend="ray")

    def key(rep):
        return [(r.query.map, r.query.name, r.planner, r.expansions, r.cost,
                 None if math.isnan(r.length) else r.length) for r in rep.rows]

    assert key(local) == key(remote) and len(key(remote)) == 3 * 6
    assert set(remote.landmark_seconds) == {"open"}


def test_fleet_benchmark_episodes_are_the_same_on_ray(tmp_path, capsys):
    import json

    from benchmarks import fleet

    def records(path):
        rs = [json.loads(x) for x in path.read_text().splitlines()]
        # the clock readings are the only fields allowed to differ; the ticks are the same
        return sorted(({**{k: v for k, v in r.items() if k not in ("wall", "planning_ms")},
                        "ticks": len(r["planning_ms"])} for r in rs),
                      key=lambda r: (r["mode"], r["seed"]))

    argv = ["--episodes", "2", "--robots", "3", "--modes", "mapf", "none", "--minutes",
            "1.5", "--random-robots", "0"]
    assert fleet.main([*argv, "--out", str(tmp_path / "local.jsonl")]) == 0
    assert fleet.main([*argv, "--backend", "ray", "--workers", "2",
                       "--out", str(tmp_path / "ray.jsonl")]) == 0
    local, remote = records(tmp_path / "local.jsonl"), records(tmp_path / "ray.jsonl")
    assert [(r["mode"], r["seed"]) for r in local] == [
        ("mapf", 1000), ("mapf", 1001), ("none", 1000), ("none", 1001)]
    assert local == remote
    assert sum(r["tasks"] for r in local) > 0  # the episodes did something to compare
    assert "| thesis | mapf | 3 | 2 |" in capsys.readouterr().out


def _die_once(task: tuple[int, str]) -> int:
    """Task 1's first attempt kills its worker process (as a lost node would)."""
    i, marker = task
    if i == 1 and not os.path.exists(marker):
        open(marker, "w").close()
        os._exit(1)
    return 10 * i


def test_a_killed_worker_has_its_task_retried(tmp_path):
    marker = str(tmp_path / "died")
    out = sorted(run_tasks(_die_once, [(i, marker) for i in range(4)], backend="ray",
                           workers=2))
    assert os.path.exists(marker)  # the worker did die
    assert out == [0, 10, 20, 30]  # and nothing was lost
