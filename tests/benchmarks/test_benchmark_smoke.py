"""The benchmark scripts run (smoke tests, small sizes): ``python -m benchmarks.<name>``
from the repository root, which imports this tree's packages."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def run(*args, timeout=600):
    env = {**os.environ, "SDL_VIDEODRIVER": "dummy", "SDL_AUDIODRIVER": "dummy"}
    out = subprocess.run([sys.executable, *args], cwd=ROOT, capture_output=True, text=True,
                         timeout=timeout, env=env)
    assert out.returncode == 0, out.stderr[-3000:]
    return out.stdout


def test_env_benchmark_quick_run():
    out = run("-m", "benchmarks.env", "--quick", "--skip-fine")
    for key in ("CartPole-v1 steps/s", "MLBWarehouse-v0 / CartPole-v1", "reset, random pool",
                "rgb_array frames/s", "RSS growth"):
        assert key in out, key


def test_dynamic_benchmark_smoke_run(tmp_path):
    out_json = tmp_path / "dyn.json"
    out = run("-m", "benchmarks.dynamic", "--episodes", "1", "--agents", "3", "--knowledge",
              "partial", "--workers", "1", "--layout", "open", "--seed", "7",
              "--out", str(out_json))
    assert "seeds 7..7" in out
    for setting in ("no replanning", "dijkstra", "astar", "bidirectional_astar",
                    "mlb_astar", "dstar_lite"):
        assert f"| 3 | partial | {setting} | 1 |" in out
    again = run("-m", "benchmarks.dynamic", "--report", str(out_json))
    assert "Dijkstra / MLB A*" in again


def test_results_in_the_repository_are_small_summaries():
    """docs/results keeps small JSON summaries (what the docs quote); raw per-replan times
    go to a compressed .npz beside them, and the tables read from either are the same."""
    import json

    from benchmarks.dynamic import load_cells, print_tables

    for path in sorted((ROOT / "docs" / "results").glob("dynamic_*.json")):
        assert path.stat().st_size < 100_000, path.name
        assert "replan_seconds" not in json.loads(path.read_text())["cells"][0]
        assert path.with_suffix(".npz").is_file()
    path = ROOT / "docs" / "results" / "dynamic_thesis_0.05.json"
    import contextlib
    import io

    tables = []
    for raw in (False, True):
        buf = io.StringIO()
        with contextlib.redirect_stdout(buf):
            print_tables(load_cells(path, raw=raw))
        tables.append(buf.getvalue())
    assert tables[0] == tables[1] and "| mlb_astar |" in tables[0]
    assert load_cells(path, raw=True)[0].goal_times
