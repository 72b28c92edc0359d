"""mlb-nav eval: counts match the episodes run, and worker counts do not change results."""

from __future__ import annotations

import csv
from dataclasses import astuple

import pytest

from mlb_nav_env.cli import main
from mlb_nav_env.jobs.evaluate import evaluate_planners


def _deterministic(rec):
    t = astuple(rec)
    return t[:11] + t[12:]  # everything but planning_time (wall clock)


def test_counts_match_the_episodes_run():
    rep = evaluate_planners(["mlb_astar", "astar"], episodes=3, seed=5,
                            env_kwargs={"layout": "open"})
    assert rep.agents == ("mlb_astar", "astar")
    for s in rep.summaries():
        rs = rep.of(s.agent)
        assert [r.seed for r in rs] == [5, 6, 7]
        assert s.episodes == 3
        assert s.successes + s.collisions + s.timeouts == 3
        assert s.successes == sum(r.success for r in rs)
    # same trips for every planner
    assert [r.reference_length for r in rep.of("astar")] == pytest.approx(
        [r.reference_length for r in rep.of("mlb_astar")], rel=0.05)


def test_same_numbers_for_any_worker_count():
    kw = {"episodes": 4, "seed": 11, "env_kwargs": {"layout": "random"}}
    one = evaluate_planners(["mlb_astar"], workers=1, **kw)
    two = evaluate_planners(["mlb_astar"], workers=2, **kw)
    assert [_deterministic(r) for r in one.records] == [_deterministic(r) for r in two.records]


def test_cli_writes_csv_markdown_and_plot(tmp_path, capsys):
    code = main(["eval", "--planners", "mlb_astar", "dijkstra", "--episodes", "2",
                 "--layout", "open", "--workers", "1", "--out", str(tmp_path)])
    assert code == 0
    out = capsys.readouterr().out
    assert "| mlb_astar | 2/2 (100%) | 0 | 0 |" in out
    with (tmp_path / "eval.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 4
    assert {r["agent"] for r in rows} == {"mlb_astar", "dijkstra"}
    assert (tmp_path / "eval.md").read_text().startswith("| agent |")
    assert (tmp_path / "eval.png").stat().st_size > 1000


def test_bad_input():
    with pytest.raises(ValueError, match="unknown planner"):
        evaluate_planners(["nope"], episodes=1)
    with pytest.raises(ValueError, match="episodes"):
        evaluate_planners(["astar"], episodes=0)


def test_dynamic_env_reports_replans_and_their_times(tmp_path, capsys):
    code = main(["eval", "--planners", "mlb_astar", "--episodes", "1", "--seed", "3",
                 "--layout", "open", "--workers", "1", "--out", str(tmp_path),
                 "--env-arg", "dynamic_obstacles=3", "--env-arg", "pallets=2",
                 "--env-arg", "replanning=true", "--env-arg", "map_knowledge=partial"])
    assert code == 0
    out = capsys.readouterr().out
    assert "replans / ep" in out and "replan median ms" in out and "replan p95 ms" in out
    with (tmp_path / "eval.csv").open() as f:
        row = next(csv.DictReader(f))
    times = [float(t) for t in row["replan_times"].split(";") if t]
    assert int(row["replans"]) == len(times) > 0 and all(t > 0 for t in times)


def test_static_env_reports_no_replanning_columns():
    rep = evaluate_planners(["mlb_astar"], episodes=1, env_kwargs={"layout": "open"})
    assert not rep.navigated and rep.records[0].replans == 0
