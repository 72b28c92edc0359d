"""mlb-nav eval never loses its finished episodes to one bad episode (issue 13): the bad
one is recorded as an error, the others run, the table reports it."""

from __future__ import annotations

import csv
import math

import pytest

import mlb_nav_env.env as env_module
from mlb_nav_env.cli import main
from mlb_nav_env.jobs.evaluate import evaluate_planners, markdown_table

BAD_SEED = 12


@pytest.fixture
def one_bad_seed(monkeypatch: pytest.MonkeyPatch) -> None:
    """Reset seed BAD_SEED raises, as the Nav2 warehouse map's seed 8675374 did."""
    real = env_module.MLBWarehouseEnv.reset

    def reset(self, *, seed=None, options=None):
        if seed == BAD_SEED:
            raise ValueError("the start (2.40, -24.835) m overlaps an obstacle")
        return real(self, seed=seed, options=options)

    monkeypatch.setattr(env_module.MLBWarehouseEnv, "reset", reset)


def test_a_bad_episode_is_an_error_and_the_others_finish(one_bad_seed: None) -> None:
    rep = evaluate_planners(["mlb_astar", "astar"], episodes=4, seed=10,
                            env_kwargs={"layout": "open"})
    for agent in ("mlb_astar", "astar"):
        rs = rep.of(agent)
        assert [r.seed for r in rs] == [10, 11, 12, 13]
        bad = [r for r in rs if r.error]
        assert [r.seed for r in bad] == [BAD_SEED]
        assert bad[0].error == "ValueError: the start (2.40, -24.835) m overlaps an obstacle"
        assert not bad[0].success and math.isnan(bad[0].driven_length)
        s = rep.summary(agent)
        assert s.episodes == 4 and s.errors == 1
        assert s.successes + s.collisions + s.timeouts + s.errors == 4
        good = [r for r in rs if not r.error]
        assert s.successes == sum(r.success for r in good) == 3  # the open floor: all arrive
    table = markdown_table(rep)
    assert table.splitlines()[0].endswith("| errors |")
    assert "| mlb_astar | 3/4 (75%) |" in table
    assert f"- mlb_astar, seed {BAD_SEED}: ValueError: the start" in table


def test_the_cli_writes_every_episode_and_reports_the_error(one_bad_seed: None, tmp_path,
                                                            capsys) -> None:
    code = main(["eval", "--planners", "mlb_astar", "--episodes", "3", "--seed", "11",
                 "--layout", "open", "--workers", "1", "--out", str(tmp_path)])
    assert code == 0
    out = capsys.readouterr().out
    assert "1 episode(s) raised an error" in out
    with (tmp_path / "eval.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert [r["seed"] for r in rows] == ["11", "12", "13"]
    assert [bool(r["error"]) for r in rows] == [False, True, False]
