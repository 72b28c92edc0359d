"""mlb-nav bench: exact planners' costs equal each other and scipy's; files and errors."""

from __future__ import annotations

import math

import numpy as np
import pytest

import warehouses
from mlb_nav_env.cli import main
from mlb_nav_env.jobs.bench import (
    BENCH_PLANNERS,
    bench,
    bench_queries,
    markdown_report,
    ranking,
    recommended,
)

EXACT = ("mlb_astar", "bidirectional_astar", "astar", "dijkstra")


@pytest.fixture(scope="module")
def report():
    return bench(bench_queries(["open", "corridors"]), repeats=1)


def test_exact_planners_cost_the_optimum(report):
    for q in report.queries:
        rows = {r.planner: r for r in report.rows_of(q)}
        assert set(rows) == set(BENCH_PLANNERS)
        opt = rows["scipy"].cost
        for p in EXACT:
            assert rows[p].cost == pytest.approx(opt, rel=1e-9)
            assert rows[p].gap <= 1e-9
        # the thesis variant is never cheaper than the optimum
        assert rows["mlb_astar[thesis]"].cost >= opt * (1 - 1e-9)


def test_rows_report_what_the_paths_are(report):
    for r in report.rows:
        if r.planner == "scipy":
            continue
        assert r.length == pytest.approx(r.result.length)
        assert r.max_cost == r.result.max_cost
        assert r.expansions > 0 and r.seconds > 0
        assert math.isnan(r.speedup) == (r.query.name != "long" or r.planner not in EXACT)


def test_speedup_is_the_thesis_time_over_ours(report):
    (q,) = [q for q in report.queries if (q.map, q.name) == ("corridors", "long")]
    row = next(r for r in report.rows_of(q) if r.planner == "mlb_astar")
    assert row.speedup == pytest.approx(0.165 / row.seconds)


def test_recommended_and_ranking(report):
    rows = report.rows_of(report.queries[0])
    assert recommended(rows) in BENCH_PLANNERS
    rank = ranking(rows)
    assert sorted(rank) == sorted(p for p in BENCH_PLANNERS if p != "scipy")
    text = markdown_report(report)
    assert "open long (Env 2)" in text and "recommended" in text


def test_cli_on_a_ros_map(tmp_path, capsys):
    occ = np.zeros((60, 100), bool)
    occ[0, :] = occ[-1, :] = occ[:, 0] = occ[:, -1] = True
    occ[10:50, 50] = True
    warehouses.save_map(occ, tmp_path / "m.yaml", resolution=0.1)
    code = main(["bench", "--layouts", "--map", str(tmp_path / "m.yaml"), "--start", "1", "3",
                 "--goal", "9", "3", "--repeats", "1", "--out", str(tmp_path / "o")])
    assert code == 0
    out = capsys.readouterr().out
    assert "| m custom | mlb_astar |" in out
    assert (tmp_path / "o" / "bench.md").is_file()
    assert (tmp_path / "o" / "bench_m_custom.png").is_file()


def test_cli_rejects_start_without_map(capsys):
    with pytest.raises(SystemExit) as e:
        main(["bench", "--layouts", "open", "--start", "1", "1", "--goal", "2", "2"])
    assert e.value.code == 2
    assert "--start and --goal need --map" in capsys.readouterr().err
