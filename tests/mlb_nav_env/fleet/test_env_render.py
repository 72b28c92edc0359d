"""Rendering of the fleet: PettingZoo's render test, robots in their colours, the CLI."""

from __future__ import annotations

import numpy as np
from pettingzoo.test import render_test

from mlb_nav_env import fleet
from mlb_nav_env.fleet.render import robot_colours


def test_pettingzoo_render_test():
    render_test(lambda render_mode=None: fleet.env(
        render_mode=render_mode, robots=3, time_limit=3.0, render_size=(300, 200)))


def test_frame_shows_each_robot_in_its_colour():
    env = fleet.parallel_env(render_mode="rgb_array", robots=4, coordination="mapf",
                             time_limit=5.0, render_size=(500, 300))
    env.reset(seed=1)
    frame = env.render()
    assert frame.shape == (300, 500, 3) and frame.dtype == np.uint8
    px = env._renderer.base.to_px(env.world.positions)
    checked = 0
    for (x, y), col in zip(px.tolist(), robot_colours(4), strict=True):
        if y < 26:  # under the text line
            continue
        checked += 1
        patch = frame[round(y) - 2:round(y) + 3, round(x) - 2:round(x) + 3].reshape(-1, 3)
        assert (np.abs(patch.astype(int) - col).sum(axis=1) < 30).any()
    assert checked >= 2
    assert fleet.parallel_env(robots=1).render() is None  # no render mode: a warning


def test_cli_fleet_writes_table_and_gif(tmp_path, capsys):
    from mlb_nav_env.cli import main

    assert main(["fleet", "--robots", "3", "--minutes", "0.2", "--seed", "2",
                 "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "tasks / robot-h" in out and "thesis mapf seed 2" in out
    gif = tmp_path / "fleet.gif"
    from PIL import Image

    with Image.open(gif) as im:
        assert im.n_frames > 10


def test_cli_fleet_bad_arguments(tmp_path, capsys):
    import pytest

    from mlb_nav_env.cli import main

    for argv, msg in ((["--robots", "0"], "--robots"), (["--minutes", "-1"], "--minutes"),
                      (["--coordination", "magic"], "invalid choice")):
        with pytest.raises(SystemExit) as e:
            main(["fleet", *argv, "--out", str(tmp_path)])
        assert e.value.code == 2
        assert msg in capsys.readouterr().err
