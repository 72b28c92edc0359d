"""mlb-nav demo and mlb-nav record write what they say."""

from __future__ import annotations

from PIL import Image

from mlb_nav_env.cli import main


def test_demo(tmp_path, capsys):
    assert main(["demo", "--repeats", "1", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "thesis long (Test 1)" in out and "scripted episode on thesis: goal" in out
    assert Image.open(tmp_path / "planners.png").size[0] == 1000
    gif = Image.open(tmp_path / "episode.gif")
    assert gif.n_frames > 50
    assert "fleet episode (12 robots, mapf" in out
    assert Image.open(tmp_path / "fleet.gif").n_frames > 100


def test_record_scripted(tmp_path, capsys):
    assert main(["record", "--scripted", "--layout", "open", "--query", "short",
                 "--frame-every", "5", "--size", "200", "150", "--out", str(tmp_path)]) == 0
    assert "goal after" in capsys.readouterr().out
    gif = Image.open(tmp_path / "episode.gif")
    assert gif.size == (200, 150) and gif.n_frames > 3



def test_record_dynamic_with_a_number_of_agents(tmp_path, capsys, monkeypatch):
    import mlb_nav_env

    seen = []
    rollout = mlb_nav_env.rollout

    def spy(env, *a, **kw):
        ep = rollout(env, *a, **kw)
        seen.append((len(env.unwrapped.world.agents), env.unwrapped.config.dynamic_obstacles))
        return ep

    monkeypatch.setattr(mlb_nav_env, "rollout", spy)
    assert main(["record", "--scripted", "--dynamic", "--agents", "3", "--layout", "open",
                 "--query", "none", "--seed", "2", "--frame-every", "20", "--size", "200",
                 "150", "--out", str(tmp_path), "--name", "dyn.gif"]) == 0
    assert seen == [(3, 3)] and Image.open(tmp_path / "dyn.gif").n_frames >= 2


def test_record_refuses_agents_without_dynamic(tmp_path, capsys):
    import pytest

    with pytest.raises(SystemExit):
        main(["record", "--scripted", "--agents", "3", "--out", str(tmp_path)])
    assert "--agents needs --dynamic" in capsys.readouterr().err
