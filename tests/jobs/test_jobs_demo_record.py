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


def test_record_scripted(tmp_path, capsys):
    assert main(["record", "--scripted", "--layout", "open", "--query", "short",
                 "--frame-every", "5", "--size", "200", "150", "--out", str(tmp_path)]) == 0
    assert "goal after" in capsys.readouterr().out
    gif = Image.open(tmp_path / "episode.gif")
    assert gif.size == (200, 150) and gif.n_frames > 3
