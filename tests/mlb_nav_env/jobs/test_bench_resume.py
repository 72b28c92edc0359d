"""mlb-nav bench writes each query's rows as it finishes and --resume takes them from an
interrupted run's partial file (issue 17)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from mlb_nav_env.cli import main
from mlb_nav_env.jobs.bench import PARTIAL, bench, bench_queries, markdown_report

ARGS = ["bench", "--layouts", "open", "--resolution", "0.1", "--repeats", "1"]


@pytest.fixture(scope="module")
def queries():
    return bench_queries(["open"], resolution=0.1)


def _paths(rep):
    return {(r.query.name, r.planner): (r.cost, r.expansions,
                                        None if r.result is None else r.result.path.tolist())
            for r in rep.rows}


def test_rows_are_written_query_by_query_and_read_back_whole(tmp_path, queries):
    path = tmp_path / PARTIAL
    rep = bench(queries, repeats=1, partial=path)
    lines = [json.loads(x) for x in path.read_text().splitlines()]
    assert lines[0] == {"header": {"repeats": 1, "cost_model": "thesis"}}
    assert [rec["query"][:2] for rec in lines[1:]] == [["open", q.name] for q in queries]
    # resuming from the complete file runs nothing and gives back the same report
    again = bench(queries, repeats=1, partial=path, resume=True)
    assert _paths(again) == _paths(rep)
    assert [r.seconds for r in again.rows] == [r.seconds for r in rep.rows]
    assert again.landmark_seconds == rep.landmark_seconds
    for a, b in zip(again.rows, rep.rows, strict=True):
        assert a.query is queries[[q.name for q in queries].index(b.query.name)]
        if b.result is not None:
            assert np.array_equal(a.result.waypoints, b.result.waypoints)
            assert a.result.origin == b.result.origin
    assert markdown_report(again) == markdown_report(rep)


def test_resume_takes_the_finished_queries_and_runs_the_rest(tmp_path, queries, capsys):
    out = tmp_path / "b"
    out.mkdir()
    full = tmp_path / "full.jsonl"
    fresh = bench(queries, repeats=1, partial=full)
    header, first, *_ = full.read_text().splitlines()
    # an interrupted run: the first query done (its mlb_astar time altered, to tell that
    # it is read back, not timed again), the second cut in the middle of its line
    rec = json.loads(first)
    mlb = next(d for d in rec["rows"] if d["planner"] == "mlb_astar")
    mlb["seconds"] = 123.0
    (out / PARTIAL).write_text(f"{header}\n{json.dumps(rec)}\n" + '{"query": ["op')
    assert main([*ARGS, "--resume", "--out", str(out)]) == 0
    text = (out / "bench.md").read_text()
    first_row = next(x for x in text.splitlines()
                     if x.startswith(f"| open {queries[0].name}") and "| mlb_astar |" in x)
    assert "| 123000.0 |" in first_row  # 123 s, read back
    resumed = [x for x in text.splitlines() if "| mlb_astar |" in x]
    assert len(resumed) == len(queries) and sum("123000.0" in x for x in resumed) == 1
    for q in queries:  # every overlay is drawn, the read-back query's too
        assert (out / f"bench_open_{q.name}.png").is_file()
    assert not (out / PARTIAL).exists()  # all in bench.md now
    # the queries run on resume found what a fresh run finds
    rep = bench(queries, repeats=1, partial=tmp_path / "p.jsonl")
    assert _paths(rep) == _paths(fresh)


def test_resume_skips_queries_of_another_costmap(tmp_path, queries):
    path = tmp_path / PARTIAL
    bench(queries, repeats=1, partial=path)
    other = bench_queries(["open"], resolution=0.1, inflation_cells=3)
    kept = path.read_text()
    rep = bench(other, repeats=1, partial=path, resume=True)  # nothing of it is reused
    assert {r.query.costmap is other[0].costmap for r in rep.rows} == {True}
    fresh = bench(other, repeats=1)
    assert _paths(rep) == _paths(fresh) != _paths(bench(queries, repeats=1))
    assert path.read_text() != kept


def test_resume_refuses_a_partial_file_of_other_repeats(tmp_path, capsys):
    out = tmp_path / "b"
    out.mkdir()
    (out / PARTIAL).write_text(json.dumps({"header": {"repeats": 5, "cost_model": "thesis"}})
                               + "\n")
    with pytest.raises(SystemExit):
        main([*ARGS, "--resume", "--out", str(out)])
    assert "written for another --repeats" in capsys.readouterr().err
