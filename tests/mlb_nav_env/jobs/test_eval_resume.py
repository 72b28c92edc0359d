"""mlb-nav eval writes its records as they arrive and --resume takes them from an
interrupted run's partial file (issue 17)."""

from __future__ import annotations

import csv
import dataclasses
import json

import pytest

from mlb_nav_env.cli import main
from mlb_nav_env.jobs.evaluate import PARTIAL, _open_partial, evaluate_planners

KW = {"layout": "open"}
HEADER = {"agents": [["mlb_astar", "mlb_astar", None]], "env_kwargs": KW}


def test_records_are_written_as_their_batches_arrive(tmp_path):
    path = tmp_path / PARTIAL
    rep = evaluate_planners(["mlb_astar"], episodes=3, seed=3, env_kwargs=KW, partial=path)
    lines = path.read_text().splitlines()
    assert json.loads(lines[0]) == {"header": HEADER}
    assert sorted(json.loads(x)["seed"] for x in lines[1:]) == [3, 4, 5]
    assert [r.seed for r in rep.records] == [3, 4, 5]


def test_resume_takes_the_partial_episodes_and_runs_the_rest(tmp_path, capsys):
    out = tmp_path / "ev"
    out.mkdir()
    first = evaluate_planners(["mlb_astar"], episodes=2, seed=3, env_kwargs=KW)
    # an interrupted run: seeds 3 and 4 done (seed 3's return altered, to tell that it is
    # read back, not run again) and a line cut in the middle
    kept = [dataclasses.replace(first.records[0], episode_return=123.0), first.records[1]]
    f = _open_partial(out / PARTIAL, HEADER, kept)
    f.write('{"agent": "mlb_a')
    f.close()
    assert main(["eval", "--planners", "mlb_astar", "--episodes", "4", "--seed", "3",
                 "--layout", "open", "--workers", "1", "--resume", "--out", str(out)]) == 0
    with (out / "eval.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert [int(r["seed"]) for r in rows] == [3, 4, 5, 6]
    assert float(rows[0]["episode_return"]) == 123.0
    fresh = evaluate_planners(["mlb_astar"], episodes=4, seed=3, env_kwargs=KW)
    for row, rec in zip(rows[1:], fresh.records[1:], strict=True):
        assert float(row["episode_return"]) == pytest.approx(rec.episode_return, abs=1e-9)
        assert int(row["steps"]) == rec.steps
    assert not (out / PARTIAL).exists()  # everything is in eval.csv now


def test_resume_refuses_a_partial_file_of_other_settings(tmp_path, capsys):
    out = tmp_path / "ev"
    out.mkdir()
    _open_partial(out / PARTIAL, {**HEADER, "env_kwargs": {"layout": "thesis"}}, []).close()
    with pytest.raises(SystemExit):
        main(["eval", "--planners", "mlb_astar", "--episodes", "2", "--layout", "open",
              "--workers", "1", "--resume", "--out", str(out)])
    assert "written for other agents or env arguments" in capsys.readouterr().err
