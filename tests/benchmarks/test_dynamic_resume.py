"""benchmarks.dynamic writes each batch of episodes as it arrives and --resume carries an
interrupted study on from that partial file (issue 17)."""

from __future__ import annotations

import json

import pytest

from benchmarks import dynamic

ARGV = ["--episodes", "3", "--agents", "3", "--knowledge", "static_only", "--settings",
        "no replanning", "mlb_astar", "--layout", "open", "--resolution", "0.1",
        "--workers", "1"]


@pytest.fixture
def batches(monkeypatch):
    """Batches of one episode, run in this process; the list of the (setting, seed) run."""
    ran: list[tuple[str, int]] = []
    real = dynamic.run_task

    def counted(task):
        ran.append((task[2], task[3]))
        return real(task)

    monkeypatch.setattr(dynamic, "_CHUNK", 1)
    monkeypatch.setattr(dynamic, "run_task", counted)
    return ran


def _cells(path):
    return [{k: v for k, v in d.items() if k not in ("replan_seconds", "stats")}
            for d in json.loads(path.read_text())["cells"]]


def test_resume_runs_only_the_batches_missing_from_the_partial_file(tmp_path, batches,
                                                                    capsys):
    out = tmp_path / "study.json"
    partial = tmp_path / "study.partial.jsonl"
    assert dynamic.main([*ARGV, "--out", str(out)]) == 0
    assert len(batches) == 6 and not partial.exists()  # removed once all is in --out
    fresh = _cells(out)
    # what the run wrote as it went: rerun, keep the file as an interrupted run leaves it
    # (the first two batches, the first one altered to tell it is read back, and a line
    # cut in the middle)
    dynamic.run((3,), ("static_only",), ("no replanning", "mlb_astar"), 3,
                        {"layout": "open", "resolution": 0.1}, 1, partial=partial)
    header, first, second, *_ = partial.read_text().splitlines()
    assert json.loads(header) == {"header": {"env_kw": {"layout": "open",
                                                         "resolution": 0.1}}}
    rec = json.loads(first)
    assert rec["task"] == [3, "static_only", "no replanning", 0, 1]
    orig = rec["cell"]["recoveries"]
    rec["cell"]["recoveries"] = {"wait": 99}
    partial.write_text(f"{header}\n{json.dumps(rec)}\n{second}\n" + '{"task": [3, "st')
    batches.clear()
    assert dynamic.main([*ARGV, "--out", str(out), "--resume"]) == 0
    assert batches == [("no replanning", 2), ("mlb_astar", 0), ("mlb_astar", 1),
                       ("mlb_astar", 2)]
    resumed = _cells(out)
    # the first cell has the altered batch in place of seed 0's own
    names = {"wait", *fresh[0]["recoveries"], *orig, *resumed[0]["recoveries"]}
    assert {k: resumed[0]["recoveries"].get(k, 0) for k in names} == {
        k: fresh[0]["recoveries"].get(k, 0) - orig.get(k, 0) + 99 * (k == "wait")
        for k in names}
    for d in (resumed[0], fresh[0]):
        d.pop("recoveries")
    assert resumed == fresh  # every count and list the same, seed by seed
    assert not partial.exists()


def test_resume_refuses_a_partial_file_of_another_layout(tmp_path, capsys):
    out = tmp_path / "study.json"
    partial = tmp_path / "study.partial.jsonl"
    partial.write_text(json.dumps({"header": {"env_kw": {"layout": "thesis",
                                                         "resolution": 0.1}}}) + "\n")
    with pytest.raises(SystemExit):
        dynamic.main([*ARGV, "--out", str(out), "--resume"])
    assert "written for other --layout or --resolution" in capsys.readouterr().err


def test_resume_needs_out(capsys):
    with pytest.raises(SystemExit):
        dynamic.main([*ARGV, "--resume"])
    assert "--resume needs --out" in capsys.readouterr().err
