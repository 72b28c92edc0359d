"""``python -m benchmarks.mapf``: a tiny run prints its tables, saves rows and re-reports."""

from __future__ import annotations

import json

from benchmarks import mapf as bench


def test_small_run_and_report(tmp_path, capsys, shared_data):
    out = tmp_path / "rows.jsonl"
    code = bench.main(["--maps", "random-32-32-20", "--small-agents", "5", "10",
                       "--solvers", "lacam", "cbs", "pibt", "--time-limit", "3",
                       "--out", str(out)])
    assert code == 0
    text = capsys.readouterr().out
    assert "### lacam" in text and "### Summary" in text and "zero invalid solutions" in text
    rows = [json.loads(line) for line in out.read_text().splitlines()]
    assert len(rows) == 6 and all(r["valid"] for r in rows)
    cbs = {r["n"]: r for r in rows if r["solver"] == "cbs"}
    lacam = {r["n"]: r for r in rows if r["solver"] == "lacam"}
    for n in (5, 10):
        assert cbs[n]["solved"] and lacam[n]["solved"]
        assert lacam[n]["sum_of_costs"] >= cbs[n]["sum_of_costs"] >= cbs[n]["lower_bound"]
    assert bench.main(["--report", str(out)]) == 0
    assert "### cbs" in capsys.readouterr().out
